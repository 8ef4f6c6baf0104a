#!/usr/bin/python3
"""Checks that an SVG file is well-formed XML with an <svg> root, and that its <title>/<desc> name
every expected string. usage: check_svg.py FILE [NAME...]; exit 0 when all hold, 1 otherwise."""
import sys
import xml.etree.ElementTree as ET

NS = '{http://www.w3.org/2000/svg}'


def main(argv):
    try:
        root = ET.parse(argv[1]).getroot()
    except ET.ParseError as e:
        print(f'{argv[1]}: not well-formed: {e}')
        return 1
    if root.tag != NS + 'svg':
        print(f'{argv[1]}: the root is {root.tag}, not svg')
        return 1
    text = ' '.join((el.text or '') for el in root.iter() if el.tag in (NS + 'title', NS + 'desc'))
    missing = [n for n in argv[2:] if n not in text]
    if missing:
        print(f'{argv[1]}: not named in <title>/<desc>: {missing}')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))

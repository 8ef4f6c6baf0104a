#!/usr/bin/python3
"""Opens the HTML reports of `subgoal compare` and `subgoal train` in headless Chromium.

usage: report_in_browser.py SUBGOAL_BINARY SCRATCH_DIR
Runs a small compare (every source) and a small train, loads each report.html with
`chromium --headless --dump-dom` and checks that the leaderboard (compare) or the room table
(train) has a row for every source, that every figure is an inline <svg>, and that nothing is
loaded from the network (no src/href to http); then takes a --screenshot and checks that it is
not blank. Exit 0 on success, 1 on a failed check, 77 (skipped) when no Chromium is installed."""
import os
import re
import shutil
import subprocess
import sys
import zlib


def chromium():
    for name in ('chromium', 'chromium-headless-shell', 'chromium-browser', 'google-chrome'):
        path = shutil.which(name)
        if path:
            return path
    return None


def browser_args(profile):
    return ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-extensions',
            '--disable-background-networking', '--disable-sync', '--user-data-dir=' + profile]


def png_pixels(path):
    """Decodes an 8-bit RGB/RGBA PNG (what Chromium writes) with the standard library."""
    data = open(path, 'rb').read()
    assert data[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
    pos, idat, width, height, ctype = 8, b'', 0, 0, 0
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], 'big')
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b'IHDR':
            width, height = int.from_bytes(body[0:4], 'big'), int.from_bytes(body[4:8], 'big')
            depth, ctype = body[8], body[9]
            assert depth == 8 and ctype in (2, 6), f'unexpected PNG format depth {depth} type {ctype}'
        elif kind == b'IDAT':
            idat += body
        pos += 12 + length
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else (b if pb <= pc else c))) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


def check_report(browser, report, keys, table_id, scratch, tag):
    failures = []
    url = 'file://' + os.path.abspath(report)
    profile = os.path.join(scratch, 'profile-' + tag)
    dom = subprocess.run([browser] + browser_args(profile) + ['--dump-dom', url], capture_output=True, text=True,
                         timeout=120).stdout
    if '<table' not in dom:
        return [f'{tag}: the browser returned no table (DOM of {len(dom)} characters)']
    table = re.search(r'<table[^>]*id="' + table_id + r'"[^>]*>(.*?)</table>', dom, re.S)
    if not table:
        return [f'{tag}: no table with id {table_id} in the DOM']
    for key in keys:
        if f'data-key="{key}"' not in table.group(1):
            failures.append(f'{tag}: no row for {key} in table {table_id}')
    if dom.count('<svg') < 1:
        failures.append(f'{tag}: no inline SVG figure')
    if re.search(r'(src|href)="https?:', dom):
        failures.append(f'{tag}: the report refers to the network')
    shot = os.path.join(scratch, f'screenshot-{tag}.png')
    if os.path.exists(shot):
        os.remove(shot)
    subprocess.run([browser] + browser_args(profile) + ['--screenshot=' + shot, '--window-size=1200,900',
                                                        '--hide-scrollbars', url],
                   capture_output=True, timeout=120)
    if not os.path.exists(shot):
        return failures + [f'{tag}: no screenshot written']
    width, height, bpp, rows = png_pixels(shot)
    colours, dark = set(), 0
    for row in rows[::4]:
        for x in range(0, width * bpp, bpp * 4):
            px = row[x:x + 3]
            colours.add(px)
            dark += sum(px) < 300
    if len(colours) < 8 or dark < 50:
        failures.append(f'{tag}: the screenshot looks blank ({len(colours)} colours, {dark} dark samples)')
    return failures


def main(argv):
    binary, scratch = argv[1], argv[2]
    browser = chromium()
    if browser is None:
        print('no Chromium installed (apt-get install chromium): skipped')
        return 77
    os.makedirs(scratch, exist_ok=True)
    sources = subprocess.run([binary, 'list', '--format', 'json'], capture_output=True, text=True)
    import json
    try:
        names = [s['name'] for s in json.loads(sources.stdout)['sources']]
    except Exception:
        names = []
    if not names:
        print('could not read the source list from `subgoal list --format json`:', sources.stdout[:200])
        return 1
    out = os.path.join(scratch, 'compare')
    run = subprocess.run([binary, 'compare', '--envs', 'two-rooms', '--slips', '0.1', '--runs', '2', '--episodes',
                          '4', '--no-progress', '--out', out], capture_output=True, text=True)
    if run.returncode != 0:
        print('compare failed:', run.stderr)
        return 1
    failures = check_report(browser, os.path.join(out, 'report.html'), names, 'leaderboard', scratch, 'compare')
    out = os.path.join(scratch, 'train')
    run = subprocess.run([binary, 'train', '--envs', 'two-rooms', '--sources', 'free-energy,betweenness', '--runs',
                          '2', '--episodes', '12', '--detection-episodes', '5', '--learner', 'intra-option-q',
                          '--no-progress', '--out', out], capture_output=True, text=True)
    if run.returncode != 0:
        print('train failed:', run.stderr)
        return 1
    failures += check_report(browser, os.path.join(out, 'report.html'),
                             ['primitives', 'free-energy', 'betweenness', 'ground-truth'], 'room-0', scratch, 'train')
    for f in failures:
        print(f)
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))

"""Tables of docs/sutton-1999.md and docs/goal-sweep.md from a `subgoal train --out DIR` result set.

usage: python3 train_table.py DIR/results.json [EPISODE ...]
Prints, per environment, task and learner, the mean steps of episode e over the runs with its 95%
Student-t interval (as `subgoal train` computes it, column `curve`) at the given episode counts, the
mean steps per episode over all episodes (area), the mean over the last --window episodes
(`final_steps`), and "faster" when the option set's interval lies entirely below primitives'. With a goal sweep it prints the goal-sweep summary instead: goals
beaten, the share with its Wilson interval, the median ratio (no interval) and the geometric-mean
ratio with its Student-t 95% interval (over goals, of ln ratio), as `subgoal train` prints them.
"""
import json
import sys


def interval(mean, lo, hi):
    if lo is None or hi is None:
        return f"{mean:.1f}"
    return f"{mean:.1f} [{lo:.1f}, {hi:.1f}]"


def main():
    doc = json.load(open(sys.argv[1]))
    episodes = [int(e) for e in sys.argv[2:]] or [1, 10, 50, 100, 200]
    for env in doc["envs"]:
        if "goal_sweep" in env:
            print(f"**{env['env']}**, {len(env['tasks'])} goals\n")
            print("| options from | learner | goals beaten | share [95% Wilson] | median ratio | geo-mean ratio [95%] |")
            print("|---|---|---|---|---|---|")
            for row in env["goal_sweep"]:
                s, g = row["share"], row["geomean_ratio"]
                print(f"| {row['options_from']} | {row['learner']} | {row['beats']}/{row['goals']} | "
                      f"{s['mean']:.2f} [{s['lo']:.2f}, {s['hi']:.2f}] | {row['median_ratio']:.3f} | "
                      f"{g['mean']:.3f} [{g['lo']:.3f}, {g['hi']:.3f}] |")
            print()
            continue
        tasks = {t["name"]: t for t in env["tasks"]}
        prim = {(r["task"], r["learner"]): r for r in env["results"] if r["options_from"] == "primitives"}
        for task in env["tasks"]:
            for learner in sorted({r["learner"] for r in env["results"]}):
                rows = [r for r in env["results"] if r["task"] == task["name"] and r["learner"] == learner]
                t = tasks[task["name"]]
                print(f"**{task['name']}** goal ({t['goal'][0]},{t['goal'][1]}), {learner}, "
                      f"optimal expected steps {t['optimal_steps']:.1f}\n")
                window = doc["config"]["near_optimal"]["window"]
                print("| options from | " + " | ".join(f"episode {e}" for e in episodes) +
                      f" | all episodes (mean steps/episode) | last {window} episodes |")
                print("|---|" + "---|" * (len(episodes) + 2))

                def versus(r, key):
                    a, p = r[key], prim[(r["task"], learner)][key]
                    text = interval(a["mean"], a["lo"], a["hi"])
                    if r["options_from"] != "primitives" and a["hi"] is not None and p["lo"] is not None \
                            and a["hi"] < p["lo"]:
                        text += " **faster**"
                    return text
                for r in rows:
                    c = r["curve"]
                    cells = [interval(c["mean"][e - 1], c["lo"][e - 1], c["hi"][e - 1]) for e in episodes]
                    print(f"| {r['options_from']} | " + " | ".join(cells) +
                          f" | {versus(r, 'area_under_curve')} | {versus(r, 'final_steps')} |")
                print()


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Checks that the README's tutorial shows what the tool really prints.

    check_readme.py --dyad build/release/samples/cli/dyad [--readme README.md] [--update]

- The YAML block after `<!-- tutorial-model: PATH -->` must be the file PATH, byte for byte.
- Every plain ``` block whose first line starts with `$ ` is a terminal session: each `$ `
  line is run by sh in a scratch folder (where `samples` is the repository's samples
  folder and the dyad tool is first on the PATH), with standard error merged into standard
  output; what it prints must be the lines that follow it, up to the next `$ ` line.
With --update the sessions' outputs are written into the README instead (after a change of
the tool's wording), and the check then passes.
Exit 0 when everything matches, 1 otherwise (each difference is printed).
"""
import argparse
import difflib
import os
import re
import subprocess
import sys
import tempfile

BLOCK = re.compile(r"```([a-z]*)\n(.*?)```", re.S)


def run_session(body, workdir, env):
    """Runs each `$ ` line of a session block; returns the block as it should read."""
    lines = body.splitlines(keepends=True)
    out = []
    for line in lines:
        if not line.startswith("$ "):
            continue
        command = line[2:].rstrip("\n")
        result = subprocess.run(["sh", "-c", "exec 2>&1\n" + command], cwd=workdir, env=env, capture_output=True,
                                text=True, timeout=120)
        out.append(line)
        out.append(result.stdout)
    return "".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dyad", required=True)
    parser.add_argument("--readme", default=os.path.join(os.path.dirname(__file__), "..", "..", "README.md"))
    parser.add_argument("--update", action="store_true")
    args = parser.parse_args()
    readme_path = os.path.abspath(args.readme)
    root = os.path.dirname(readme_path)
    text = open(readme_path, encoding="utf-8").read()
    failures = 0

    for match in re.finditer(r"<!-- tutorial-model: (\S+) -->\n```yaml\n(.*?)```", text, re.S):
        wanted = open(os.path.join(root, match.group(1)), encoding="utf-8").read()
        if match.group(2) != wanted:
            failures += 1
            print(f"README: the tutorial's model differs from {match.group(1)}:")
            sys.stdout.writelines(difflib.unified_diff(wanted.splitlines(True), match.group(2).splitlines(True),
                                                       match.group(1), "README.md"))
    if "<!-- tutorial-model:" not in text:
        failures += 1
        print("README: no <!-- tutorial-model: PATH --> block")

    env = dict(os.environ)
    env["PATH"] = os.path.dirname(os.path.abspath(args.dyad)) + os.pathsep + env.get("PATH", "")
    sessions = 0
    with tempfile.TemporaryDirectory() as workdir:
        os.symlink(os.path.join(root, "samples"), os.path.join(workdir, "samples"))
        pieces = []
        last = 0
        for match in BLOCK.finditer(text):
            body = match.group(2)
            if match.group(1) or not body.startswith("$ "):
                continue
            sessions += 1
            actual = run_session(body, workdir, env)
            if actual != body:
                if args.update:
                    pieces.append(text[last:match.start(2)])
                    pieces.append(actual)
                    last = match.end(2)
                else:
                    failures += 1
                    first = body.splitlines()[0]
                    print(f"README: the session '{first}' prints something else now:")
                    sys.stdout.writelines(difflib.unified_diff(body.splitlines(True), actual.splitlines(True),
                                                               "README.md", "dyad"))
        if args.update and pieces:
            pieces.append(text[last:])
            open(readme_path, "w", encoding="utf-8").write("".join(pieces))
            print(f"README: {len(pieces) // 2} session(s) updated")
    if sessions == 0:
        failures += 1
        print("README: no terminal session (a ``` block starting with '$ ') found")
    if failures:
        print(f"README: {failures} difference(s); after a deliberate change of the tool's output, rerun with --update")
        return 1
    print(f"README: the tutorial's model and {sessions} session(s) match the tool")
    return 0


if __name__ == "__main__":
    sys.exit(main())

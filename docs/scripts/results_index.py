#!/usr/bin/env python3
"""Write results/INDEX.md: every file under results/ with how it was made
(the command where the docs give one for it, else the section of the docs
that describes it), the commit that added it, that commit's date, and the
build a summary.json records. Run from the repository root:
    python3 docs/scripts/results_index.py
"""
import glob
import json
import os
import re
import subprocess

CMD = re.compile(r"`((?:rbc-sph|cargo run|cargo test|python3|benches/)[^`]*)`")


def git(*args):
    return subprocess.run(["git", *args], capture_output=True, text=True).stdout


def slug(heading):
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def sections(path):
    """(anchor, paragraph) for every paragraph of a Markdown page."""
    out, anchor = [], ""
    for para in re.split(r"\n\s*\n", open(path).read()):
        for line in para.splitlines():
            if line.startswith("#"):
                anchor = slug(line.lstrip("#"))
        out.append((anchor, para))
    return out


def made_by(f, pages):
    """The one command a paragraph that names `f` gives, or its section."""
    names = [f, "../" + f]
    parts = f.split("/")[:-1]
    folders = ["/".join(parts[:k]) + "/" for k in range(len(parts), 1, -1)]
    # A section naming the file itself before one naming only its folder.
    named, folder = None, None
    for page, paras in pages.items():
        for anchor, para in paras:
            flat = " ".join(para.split())
            if any(n in flat for n in names):
                cmds = CMD.findall(flat)
                if len(set(cmds)) == 1:
                    return f"`{cmds[0]}`"
                named = named or (page, anchor)
            elif not folder and any(d in flat for d in folders):
                folder = (page, anchor)
    fallback = named or folder
    if fallback:
        page, anchor = fallback
        link = os.path.relpath(page, "results") + (f"#{anchor}" if anchor else "")
        return f"see [{page}{'#' + anchor if anchor else ''}]({link})"
    return "not recorded"


def added(f):
    log = git("log", "--follow", "--diff-filter=A", "--format=%h %ad", "--date=short", "--", f)
    lines = [l for l in log.splitlines() if l.strip()]
    return lines[-1].split() if lines else ["?", "?"]


def built(f):
    if not f.endswith(".json"):
        return ""
    try:
        d = json.load(open(f))
    except (ValueError, OSError):
        return ""
    b = d.get("build") if isinstance(d, dict) else None
    return b.get("commit", "") if isinstance(b, dict) else ""


def main():
    files = [f for f in git("ls-files", "results").split() if f != "results/INDEX.md"]
    pages = {p: sections(p) for p in ["README.md", *sorted(glob.glob("docs/*.md"))]}
    pages.update({p: sections(p) for p in sorted(glob.glob("results/**/README.md", recursive=True))})
    rows = ["| file | made by | added in | date | build recorded |", "|---|---|---|---|---|"]
    for f in files:
        commit, date = added(f)
        rel = os.path.relpath(f, "results")
        rows.append(f"| [{rel}]({rel}) | {made_by(f, pages)} | {commit} | {date} | {built(f)} |")
    head = [
        "# Results index",
        "",
        "Every file under `results/`, with how it was made: the command where the",
        "docs give one for it, else the section of the docs that describes the run;",
        "the commit that added the file and its date; and the build (`commit`,",
        "`-dirty` when the tree differed) that a `summary.json` records, where it",
        "records one (summaries made before builds were recorded carry none).",
        "Folders are by study. Made by `python3 docs/scripts/results_index.py`.",
        "",
    ]
    open("results/INDEX.md", "w").write("\n".join(head + rows) + "\n")


if __name__ == "__main__":
    main()

"""Writes samples.js: the teaching models of samples/ as one JavaScript array, so that the
page needs no request to show them (it also opens from a folder, file://)."""
import json
import pathlib
import sys

# The default sample first, then the paper's mechanisms, then the others by name.
ORDER = ["fourbar", "fourbar-coupler", "stephenson3", "pingpong", "slider-crank", "five-bar"]


def main() -> None:
    out = pathlib.Path(sys.argv[1])
    files = [pathlib.Path(p) for p in sys.argv[2:]]
    files.sort(key=lambda p: (ORDER.index(p.stem) if p.stem in ORDER else len(ORDER), p.stem))
    models = []
    for path in files:
        text = path.read_text(encoding="utf-8")
        title = next((line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("name:")), path.stem)
        models.append({"id": path.stem, "file": path.name, "title": title, "text": text})
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("// Generated from samples/*.yaml by samples/web/embed_samples.py.\nwindow.DYAD_SAMPLES = "
                   + json.dumps(models, ensure_ascii=False, indent=1) + ";\n", encoding="utf-8")


if __name__ == "__main__":
    main()

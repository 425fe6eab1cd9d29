"""Writes a table into bench/RESULTS.md between a script's own begin and end markers (appended
under a heading the first time), so that re-running a benchmark script replaces its figures."""
import os

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "RESULTS.md")


def write_block(name, heading, table):
    """Replaces the text between <!-- NAME: begin --> and <!-- NAME: end --> with table."""
    begin, end = f"<!-- {name}: begin -->", f"<!-- {name}: end -->"
    text = open(RESULTS).read() if os.path.exists(RESULTS) else ""
    block = f"{begin}\n{table}\n{end}"
    if begin in text and end in text:
        text = text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    else:
        text += f"\n## {heading}\n\n{block}\n"
    with open(RESULTS, "w") as out:
        out.write(text)

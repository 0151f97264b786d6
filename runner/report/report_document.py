"""The report as a list of blocks (headings, paragraphs, lists, tables, images, code), rendered to
Markdown and to one self-contained HTML file with the PNGs embedded as data URIs."""

import base64
import html
import os
import re


class Document:
    def __init__(self):
        self.blocks = []

    def h(self, level, text):
        self.blocks.append(("h", level, text))

    def p(self, text):
        self.blocks.append(("p", text))

    def items(self, items):
        if items:
            self.blocks.append(("list", list(items)))

    def table(self, headers, rows):
        self.blocks.append(("table", headers, rows))

    def image(self, name, caption):
        self.blocks.append(("img", name, caption))

    def code(self, text):
        self.blocks.append(("code", text))

    def add(self, part):
        """Appends the blocks of another document (a section built on its own)."""
        self.blocks += part.blocks

    def markdown(self):
        out = []
        for b in self.blocks:
            if b[0] == "h":
                out.append("#" * b[1] + " " + b[2])
            elif b[0] == "p":
                out.append(b[1])
            elif b[0] == "list":
                out.append("\n".join("- " + i for i in b[1]))
            elif b[0] == "table":
                out.append("\n".join(["| " + " | ".join(b[1]) + " |", "|" + "---|" * len(b[1])] +
                                     ["| " + " | ".join(str(c) for c in row) + " |" for row in b[2]]))
            elif b[0] == "img":
                out.append(f"![{b[2]}](plots/{b[1]}.png)\n\n{b[2]} ([SVG](plots/{b[1]}.svg))")
            elif b[0] == "code":
                out.append("    " + b[1].replace("\n", "\n    "))
        return "\n\n".join(out) + "\n"

    def html(self, plot_dir, title):
        def inline(text):
            t = html.escape(text, quote=False)
            t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
            return re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)

        out = ["<!DOCTYPE html>", "<html><head><meta charset=\"utf-8\">", f"<title>{html.escape(title)}</title>",
               "<style>body{font-family:sans-serif;max-width:70em;margin:auto;padding:1em}"
               "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px 6px;"
               "font-size:90%}img{max-width:100%}pre{background:#f4f4f4;padding:0.5em}</style></head><body>"]
        for b in self.blocks:
            if b[0] == "h":
                out.append(f"<h{b[1]}>{inline(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                out.append(f"<p>{inline(b[1])}</p>")
            elif b[0] == "list":
                out.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in b[1]) + "</ul>")
            elif b[0] == "table":
                out.append("<table><tr>" + "".join(f"<th>{inline(c)}</th>" for c in b[1]) + "</tr>" +
                           "".join("<tr>" + "".join(f"<td>{inline(str(c))}</td>" for c in row) + "</tr>"
                                   for row in b[2]) + "</table>")
            elif b[0] == "img":
                with open(os.path.join(plot_dir, b[1] + ".png"), "rb") as f:
                    data = base64.b64encode(f.read()).decode("ascii")
                out.append(f"<figure><img alt=\"{html.escape(b[2])}\" src=\"data:image/png;base64,{data}\">"
                           f"<figcaption>{inline(b[2])}</figcaption></figure>")
            elif b[0] == "code":
                out.append(f"<pre>{html.escape(b[1])}</pre>")
        out.append("</body></html>")
        return "\n".join(out) + "\n"


def write_atomically(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)

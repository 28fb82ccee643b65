"""Imported by the notebooks' fork server (:data:`intent.report.schedule.CHILD_PRELOAD`) only:
one offline export of an empty notebook there, so that every notebook's process, a fork of
that server, finds nbconvert's templates, its CSS and the lexers loaded. The first export in a
process costs about 0.9 s, the next about 0.1 s; the pages are the same either way (only
caches are warm). A failure here is left to the real export, which would meet it again."""
from __future__ import annotations


def warm_up() -> None:
    import nbformat

    from .execute import export_html

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("warm-up"),
                                         nbformat.v4.new_code_cell("1")])
    export_html(nb, "warm-up")


try:
    warm_up()
except Exception:   # noqa: BLE001 (the real export reports it)
    pass

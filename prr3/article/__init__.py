"""The article: the paper as one web page and a PDF, built from the committed executed notebooks.

``site`` builds the page: ``notebook`` makes the notebooks chapters (cells and outputs as
HTML), ``numbering`` numbers their figures, tables and equations, ``markdown`` renders their
Markdown and ``page`` assembles the front matter, build note and template; ``xref`` links
figures, equations and citations; ``mathml`` turns TeX into MathML; ``bibliography`` holds
the cited works; ``readme`` and ``htmltable`` read the README's tables and the CSV tables;
``pdf`` prints the page with headless Chromium; ``provenance`` gives the versions every
notebook prints.  The article may import every layer below it up to :mod:`prr3.plotting`
and the package root's ``checks``, ``files``, ``checkout`` and ``nbclean``; it does not
import :mod:`prr3.explore`.
"""

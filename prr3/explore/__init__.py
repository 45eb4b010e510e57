"""The explorer: a design's poses and maps, interactively.

``explorer`` holds the pure functions (reports, drawings, cached maps), ``widgets`` the
ipywidgets views over them, and ``app`` serves them as a web application with Voila.
The explorer may import every layer below it up to :mod:`prr3.plotting` and the package
root's ``checks`` and ``files``; it does not import :mod:`prr3.article`.
"""

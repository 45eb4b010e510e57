"""Scripts a browser driving the app evaluates in its page (tests/test_app.py,
``benchmarks/explorer.py --browser``): when the map changes, and how the page fits the window.

Plain JavaScript strings for Playwright's ``page.evaluate``; the app itself runs no script of prr3's.
"""
from __future__ import annotations

__all__ = ["MAP_RECORDER_JS", "NARROW_PAGE_JS"]

#: A script for a browser driving the app (tests/test_app.py, benchmarks/explorer.py --browser):
#: evaluated in the page, it starts ``window.__prr3 = {input, changes, poses}``: ``input`` the time
#: (performance.now(), ms) of the first keydown/input/change event after it ran, ``changes`` one
#: ``{t, w}`` per new picture of the map, once decoded (``w`` its natural width, 0 if it failed),
#: ``poses`` the same for the picture of the pose (drawn after the map: the kernel's last work).
MAP_RECORDER_JS = """() => {
  window.__prr3 = {input: null, changes: [], poses: []};
  for (const [cls, key] of [['prr3-map-image', 'changes'], ['prr3-pose-image', 'poses']]) {
    const img = document.querySelector('img.' + cls);
    if (img.__prr3_watched) continue;  // a new picture when the architecture menu rebuilds the views
    img.__prr3_watched = true;
    new MutationObserver(() => {
      const rec = window.__prr3;
      img.decode().then(() => rec[key].push({t: performance.now(), w: img.naturalWidth}),
                        () => rec[key].push({t: performance.now(), w: 0}));
    }).observe(img, {attributes: true, attributeFilter: ['src']});
  }
  if (!window.__prr3_armed) {
    window.__prr3_armed = true;
    for (const ev of ['keydown', 'input', 'change'])
      document.addEventListener(ev, () => { if (window.__prr3.input === null) window.__prr3.input = performance.now(); }, true);
  }
}"""

#: A script returning how the page fits the window: the page's and the window's widths (px),
#: the boxes ``{x, y, w, h}`` of both pictures and of the first slider, the narrowest visible
#: control (px) -- what a narrow-screen check needs.
NARROW_PAGE_JS = """() => {
  const box = (el) => { const r = el.getBoundingClientRect(); return {x: r.left, y: r.top, w: r.width, h: r.height}; };
  const controls = Array.from(document.querySelectorAll('[class*="prr3-control-"]')).filter((e) => e.offsetParent);
  return {page: document.documentElement.scrollWidth, window: window.innerWidth,
          pose: box(document.querySelector('img.prr3-pose-image')),
          map: box(document.querySelector('img.prr3-map-image')),
          slider: box(document.querySelector('.prr3-control-x')),
          narrowest: Math.min(...controls.map((e) => e.getBoundingClientRect().width))};
}"""

"""Analysis: the paper's studies of a design.

Singularities, the characteristic length and isotropy, symmetries, aspects, the exact
workspace boundary, distances to the singularities, the exact best 1/kappa over theta
(``orientation``), the isoconditioning loci, the global index, its quadrature and sampling
protocols, Table 1, and the smaller studies behind the notebooks (``scale``, ``shape``,
``edge_peak``).  Analysis may import :mod:`prr3.arch`, :mod:`prr3.engine`,
:mod:`prr3.motion` and the package root's ``checks`` and ``files``; nothing in it imports
a layer above.
"""

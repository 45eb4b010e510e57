"""The engine: the compiled core, generated per architecture from one generic source.

``template`` specialises the kernel templates of ``posekernel`` (a pose: legs, Jacobian
rows, closed-form 1/kappa) and ``optimiser`` (the exact best over theta) with an
architecture's compiled leg functions (``kernels``); ``arcs`` solves the reachable theta
arcs and ``conditioning`` holds the batched 3x3 condition numbers.  The engine may import
:mod:`prr3.arch` and the package root's ``checks``; nothing in it imports a layer above.
"""

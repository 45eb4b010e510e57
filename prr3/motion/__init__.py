"""Motion: poses and joints of any architecture.

Working modes and inverse kinematics (``kinematics``), the Jacobians A, B, A_bar, K_bar
(``jacobians``), the direct kinematics by Newton's method (``forward``) and every solution
of it (``closure``, ``polish``, ``assembly``, ``direct``), and paths of poses across working modes
(``paths``).  Motion may import :mod:`prr3.arch`, :mod:`prr3.engine` and the package
root's ``checks``; nothing in it imports a layer above.
"""

"""recla: coupled loads reanalysis for modified structures.

A launch-vehicle (LV) vendor runs a coupled loads analysis (CLA) of a spacecraft (SC) on the
LV and hands back a few system modes. When the SC changes, recla predicts the coupled response
of the changed structure from those truncated modes and the changed component's Craig-Bampton
(CB) model, without the LV model.

The pipeline, one module per step::

    elements -> assembly -> condensation -> craig_bampton -> coupling -> modal
             -> integrate -> cla -> reanalysis -> recovery -> metrics -> io -> report -> cli

Sets and coordinates
--------------------
These letters are used in every docstring and local variable name of the package.

====== =====================================================================================
letter meaning
====== =====================================================================================
``i``  fixed-interface normal-mode coordinates of the component, ``q`` (n_i)
``b``  boundary DOFs shared by the component and the main structure, ``u_b`` (n_b)
``e``  main-structure DOFs other than b, ``u_e`` (n_e); external forces act here
``c``  the component's CB coordinates ``p = [q; u_b]`` (n_c = n_i + n_b), modal first
``j``  retained system modes, rigid and elastic, ``Q`` (n_j)
``s``  static (massless, infinite-frequency) system modes, kept only when every mode is
       kept (n_s); see :mod:`recla.modal`
====== =====================================================================================

System coordinates are ``x = [q; u_b; u_e]``. Units are SI throughout.
"""

from recla.checks import InputError

__all__ = ["InputError"]
__version__ = "0.1.0"

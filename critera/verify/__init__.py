"""Certify a program as the controller runs it (``critera verify``).

- :mod:`critera.verify.reader`: the program read as the controller reads it (RS274/NGC
  motion blocks, streamed, positioned errors), with :mod:`~critera.verify.words` (a
  line's words), :mod:`~critera.verify.interpreter` (the modal state, the moves) and
  :mod:`~critera.verify.moves` (the data read);
- :mod:`critera.verify.segments`: interval kinematics along a segment interpolated in
  the controller's coordinates (x y z + roll pitch yaw);
- :mod:`critera.verify.certify`: every segment decided by bisection of its parameter;
- :mod:`critera.verify.program`: the whole program, chunk by chunk
  (:func:`~critera.verify.program.verify_program`), and its result;
- :mod:`critera.verify.document`: the JSON document of a result;
- :mod:`critera.verify.refine`: ``solve --gcode --verify``: blocks added where the
  interpolation breaks a constraint, until the program is certified.
"""

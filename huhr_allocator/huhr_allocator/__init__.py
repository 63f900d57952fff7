"""Thrust allocation node of HUHR: body wrench to eight thruster inputs with saturation handling (paper eq. (7), (17))."""

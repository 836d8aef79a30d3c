"""gpcore: Gaussian-process regression of radiance functions on the sphere.

The mathematics of Marques, Bouville, Bouatouch, "Gaussian Process for
Radiance Functions on the S^2 Sphere" (CGF 2022), in plain numpy/scipy.
Modules are named for what they hold:

- :mod:`gpcore.sphere`     Fibonacci sets, rotations, the direction convention
- :mod:`gpcore.equirect`   equirect pixel grid, solid angles, bilinear lookup
- :mod:`gpcore.kernels`    ks, kp0, kp1, kgd (eqs 2, 3, 4, 7)
- :mod:`gpcore.spectral`   Legendre coefficients a_l (eqs 17-21)
- :mod:`gpcore.sh`         real orthonormal SH, IPI, reference coefficients
- :mod:`gpcore.linalg`     the one guarded Cholesky
- :mod:`gpcore.regression` GP posterior mean/variance (eqs 9-14)
- :mod:`gpcore.likelihood` log likelihood (eq 15) and profiled likelihood (eq 25)
- :mod:`gpcore.sh_gp`      GP -> SH transform (eqs 34-38)
"""

__version__ = "0.1.0"

"""The polynomials of the vector kernels' sine, cosine and arctangent (native/src/kernels_avx2.cpp),
made again: each the interpolant at Chebyshev nodes of what remains of the function's series after
its first term, in 60-digit arithmetic (mpmath), rounded to doubles; then the largest relative error of
the whole approximation on its interval, measured on a dense grid. Nearly the minimax polynomial, and
shorter than the Taylor series of the same accuracy (11 terms for the arctangent instead of 19).

    python3 scripts/kernel_polynomials.py      (Debian: python3-mpmath)
"""
import mpmath as mp

mp.mp.dps = 60


def interpolant(f, z_max, degree):
    """Coefficients (ascending powers of z) of the polynomial through f at degree + 1 Chebyshev nodes
    of [0, z_max]."""
    n = degree + 1
    nodes = [z_max / 2 * (1 + mp.cos(mp.pi * (2 * k + 1) / (2 * n))) for k in range(n)]
    a = mp.matrix([[z ** j for j in range(n)] for z in nodes])
    return [float(c) for c in mp.lu_solve(a, mp.matrix([f(z) for z in nodes]))]


def worst(exact, approx, x_max, points=4000):
    return max(abs(approx(x) / exact(x) - 1) for x in (x_max * i / points for i in range(1, points + 1)))


def horner(c, z):
    return sum(mp.mpf(cj) * z ** j for j, cj in enumerate(c))


def main():
    quarter = mp.pi / 4
    eighth = mp.tan(mp.pi / 8)  # the arctangent's reduced argument: |t| <= tan(pi/8)
    # sin r = r + r z S(z), cos r = 1 + z C(z), atan t = t + t z A(z); z = r^2 or t^2
    parts = [
        ("sin_coef", lambda z: (mp.sin(mp.sqrt(z)) / mp.sqrt(z) - 1) / z, quarter, 5,
         mp.sin, lambda c: lambda r: r + r ** 3 * horner(c, r * r)),
        ("cos_coef", lambda z: (mp.cos(mp.sqrt(z)) - 1) / z, quarter, 6,
         mp.cos, lambda c: lambda r: 1 + r ** 2 * horner(c, r * r)),
        ("atan_coef", lambda z: (mp.atan(mp.sqrt(z)) / mp.sqrt(z) - 1) / z, eighth, 10,
         mp.atan, lambda c: lambda t: t + t ** 3 * horner(c, t * t)),
    ]
    for name, remainder, x_max, degree, exact, approx in parts:
        c = interpolant(remainder, x_max ** 2, degree)
        print(f"// largest relative error on [0, {mp.nstr(x_max, 6)}]: {mp.nstr(worst(exact, approx(c), x_max), 2)}")
        print(f"static constexpr double {name}[] = {{{', '.join(repr(v) for v in c)}}};")


if __name__ == "__main__":
    main()

"""Element matrices of the NASTRAN cards read (plain arrays in, arrays out).

Six DOFs per grid, ``(u1, u2, u3, r1, r2, r3)`` translations and rotations (right-hand
rule) along the axes of the basic system; each function returns matrices on those DOFs
of the element's grids in order.

- Shell triangle (CTRIA3; a CQUAD4 is the mean of its two splits into triangles along
  either diagonal): in the element's plane, bending by the Discrete Kirchhoff Triangle
  and the reduced-cubic consistent mass of the built-in plate (structure.elements, the
  same functions), membrane by the constant-strain triangle with lumped in-plane mass
  ``rho t A / 3`` per corner, and a drilling spring ``drill x E t A`` on the rotation
  about the normal relative to the element's mean, ``drill = 1e-6 K6ROT`` (PARAM,K6ROT,
  default 100 as in MSC Nastran; the same role as NASTRAN's, not its formula);
  rotary inertia is omitted (Kirchhoff).
- Beam (CBAR, CBEAM of constant section): Euler-Bernoulli with St Venant torsion
  (Przemieniecki 1968, ch. 5), consistent mass of the cubic/linear shape functions, with
  the torsional inertia ``rho (I1 + I2)`` for a CBEAM and none for a CBAR (as MSC
  Nastran's CBAR: PT145's torsion frequencies, tests/verification); plane 1 (element x-y) bends with E I1, plane
  2 (x-z) with E I2; the element y axis is the orientation vector's part normal to x.
- CONM2: mass at an offset with its inertia about its centre of gravity.
- Lumped masses (PARAM,COUPMASS absent or not positive, NASTRAN's default): a shell's
  mass ``(rho t + nsm) A`` and a beam's ``(rho A + nsm) L`` shared equally among its
  grids on the three translations, no rotary inertia (:func:`lumped_mass`).
"""
from __future__ import annotations

import numpy as np

from ..structure.elements import cubic_mass, dkt_stiffness, plate_rigidity

#: drilling stiffness per unit E t A and unit K6ROT (a small fraction: the in-plane
#: rotation carries no load in the cards read)
DRILL = 1e-6
#: PARAM,K6ROT when the deck does not set it (MSC Nastran's default)
K6ROT = 100.0


def _frame(p):
    """Local axes (3, 3) rows e1, e2, n of a triangle p (3, 3): e1 along side 1-2."""
    e1 = p[1] - p[0]
    e1 = e1 / np.linalg.norm(e1)
    n = np.cross(p[1] - p[0], p[2] - p[0])
    area2 = np.linalg.norm(n)
    if area2 <= 0:
        raise ValueError("degenerate triangle")
    n = n / area2
    e2 = np.cross(n, e1)
    return np.array([e1, e2, n]), 0.5 * area2


def shell_triangle(p, t, E, nu, rho, nsm=0.0, k6rot=K6ROT):
    """(K, M) (18, 18) of a flat shell triangle with corners p (3, 3), thickness t."""
    R, area = _frame(np.asarray(p, float))
    xy = (np.asarray(p, float) - p[0]) @ R[:2].T                     # (3, 2) local
    Kb = dkt_stiffness(xy[None], plate_rigidity(E, nu, t))[0]        # (9, 9) w, rx, ry
    Mb = cubic_mass(xy[None], rho * t + nsm)[0]
    # membrane CST
    x, y = xy[:, 0], xy[:, 1]
    b = np.array([y[1] - y[2], y[2] - y[0], y[0] - y[1]])
    c = np.array([x[2] - x[1], x[0] - x[2], x[1] - x[0]])
    B = np.zeros((3, 6))
    B[0, 0::2] = b
    B[1, 1::2] = c
    B[2, 0::2] = c
    B[2, 1::2] = b
    B /= 2.0 * area
    Dm = E * t / (1 - nu ** 2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, 0.5 * (1 - nu)]])
    Km = area * B.T @ Dm @ B
    Kl = np.zeros((18, 18))
    Ml = np.zeros((18, 18))
    mem = np.array([[6 * i, 6 * i + 1] for i in range(3)]).ravel()
    ben = np.array([[6 * i + 2, 6 * i + 3, 6 * i + 4] for i in range(3)]).ravel()
    drl = np.array([6 * i + 5 for i in range(3)])
    Kl[np.ix_(mem, mem)] = Km
    Kl[np.ix_(ben, ben)] = Kb
    Kl[np.ix_(drl, drl)] = DRILL * k6rot * E * t * area * (np.eye(3) - 1.0 / 3.0)
    Ml[np.ix_(ben, ben)] = Mb
    Ml[mem, mem] = (rho * t + nsm) * area / 3.0
    T = np.kron(np.eye(6), R)                                      # local = T global
    return T.T @ Kl @ T, T.T @ Ml @ T


def shell_quad(p, t, E, nu, rho, nsm=0.0, k6rot=K6ROT):
    """(K, M) (24, 24) of a CQUAD4 (corners p (4, 3)): the mean of the splits 1-2-3 +
    1-3-4 and 1-2-4 + 2-3-4."""
    p = np.asarray(p, float)
    K = np.zeros((24, 24))
    M = np.zeros((24, 24))
    for tri in ((0, 1, 2), (0, 2, 3), (0, 1, 3), (1, 2, 3)):
        k, m = shell_triangle(p[list(tri)], t, E, nu, rho, nsm, k6rot)
        d = np.array([6 * i + j for i in tri for j in range(6)])
        K[np.ix_(d, d)] += 0.5 * k
        M[np.ix_(d, d)] += 0.5 * m
    return K, M


def beam(pa, pb, v, A, I1, I2, J, E, G, rho, nsm=0.0, torsional_inertia=True):
    """(K, M) (12, 12) of a straight beam from pa to pb, orientation vector v; the mass
    moment of inertia about its axis ``rho (I1 + I2)`` per length when
    ``torsional_inertia`` (CBEAM), none otherwise (CBAR)."""
    pa, pb, v = (np.asarray(a, float) for a in (pa, pb, v))
    L = np.linalg.norm(pb - pa)
    ex = (pb - pa) / L
    vy = v - (v @ ex) * ex
    if np.linalg.norm(vy) <= 1e-12 * np.linalg.norm(v):
        raise ValueError("orientation vector parallel to the beam")
    ey = vy / np.linalg.norm(vy)
    ez = np.cross(ex, ey)
    R = np.array([ex, ey, ez])
    K = np.zeros((12, 12))
    a = E * A / L
    K[np.ix_([0, 6], [0, 6])] = a * np.array([[1, -1], [-1, 1]])
    g = G * J / L
    K[np.ix_([3, 9], [3, 9])] = g * np.array([[1, -1], [-1, 1]])

    def bend(EI):
        return EI / L ** 3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                                       [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])

    def bmass(mu):
        return mu * L / 420.0 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L * L, 13 * L, -3 * L * L],
                                          [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L * L, -22 * L, 4 * L * L]])
    # plane 1 (x-y): v and rz; plane 2 (x-z): w and -ry
    s1 = np.diag([1.0, 1.0, 1.0, 1.0])
    d1 = [1, 5, 7, 11]
    d2 = [2, 4, 8, 10]
    s2 = np.diag([1.0, -1.0, 1.0, -1.0])
    K[np.ix_(d1, d1)] += s1 @ bend(E * I1) @ s1
    K[np.ix_(d2, d2)] += s2 @ bend(E * I2) @ s2
    mu = rho * A + nsm
    M = np.zeros((12, 12))
    M[np.ix_([0, 6], [0, 6])] = mu * L / 6.0 * np.array([[2, 1], [1, 2]])
    if torsional_inertia:
        M[np.ix_([3, 9], [3, 9])] = rho * (I1 + I2) * L / 6.0 * np.array([[2, 1], [1, 2]])
    M[np.ix_(d1, d1)] += s1 @ bmass(mu) @ s1
    M[np.ix_(d2, d2)] += s2 @ bmass(mu) @ s2
    T = np.kron(np.eye(4), R)
    return T.T @ K @ T, T.T @ M @ T


def _skew(x):
    return np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])


def conm2(mass, offset, inertia):
    """M (6, 6) at the grid of a mass ``mass`` whose centre is at ``offset`` from the
    grid (basic axes) with inertia ``inertia`` (3, 3) about its centre: the point's
    velocity is u' + r' x offset."""
    X = np.asarray(offset, float)
    Gm = np.hstack([np.eye(3), -_skew(X)])
    M = mass * Gm.T @ Gm
    M[3:, 3:] += np.asarray(inertia, float)
    return M


def lumped_mass(total: float, n_grids: int) -> np.ndarray:
    """M (6 n, 6 n): ``total`` shared equally among ``n_grids`` grids on T1, T2, T3."""
    d = np.tile([1.0, 1.0, 1.0, 0.0, 0.0, 0.0], n_grids) * (total / n_grids)
    return np.diag(d)


def shell_area(p) -> float:
    """Area of a flat triangle or quadrilateral with corners p (3 or 4, 3)."""
    p = np.asarray(p, float)
    if p.shape[0] == 3:
        return 0.5 * float(np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0])))
    return 0.5 * float(np.linalg.norm(np.cross(p[2] - p[0], p[3] - p[1])))

"""Exact LTI integration speed, side by side in one process.

1. 30 uncoupled modes (4 force inputs) x 1e6 steps: packfatigue's
   ``simulate_modal`` against ``scipy.signal.lsim`` (first-order hold) of the
   same 60-state system and against a plain per-mode FOH recursion compiled
   with numba (the peer a careful engineer would write).
2. A coupled ~80-state, 8-input system (a non-proportionally damped chain
   of 40 masses) x 1e6 steps: ``simulate_lti`` against ``lsim``.
3. A 10 s run at 2 kHz (Nyquist-correct for modes up to 200 Hz) of the
   coupled system, the size of one simulated road.

    python benches/lti_peers.py [--steps 1000000] [--repeat 3]

Prints seconds, ratios, and the largest difference to lsim (relative to the
largest output) so that speed is never bought with accuracy.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.linalg
import scipy.signal

import packfatigue as pf


def best_time(f, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def rel(y, ref):
    return float(np.max(np.abs(y - ref)) / np.max(np.abs(ref)))


# --- the numba peer: one FOH recursion per mode -----------------------------


def foh_mode(w, z, h):
    """(Phi, Ga, Gb) of q'' + 2 z w q' + w^2 q = p, by scipy's expm."""
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    big = np.zeros((4, 4))
    big[:2, :2] = a * h
    big[:2, 2] = [0.0, h]
    big[2, 3] = 1.0
    e = scipy.linalg.expm(big)
    return e[:2, :2], e[:2, 2] - e[:2, 3], e[:2, 3]


def numba_peer():
    import numba

    @numba.njit(cache=True)
    def run(phi, ga, gb, lmat, u):
        nm = phi.shape[0]
        m, n = u.shape
        q = np.empty((nm, n))
        for j in range(nm):
            x0 = 0.0
            x1 = 0.0
            p_prev = 0.0
            for i in range(m):
                p_prev += lmat[j, i] * u[i, 0]
            q[j, 0] = 0.0
            for k in range(1, n):
                p = 0.0
                for i in range(m):
                    p += lmat[j, i] * u[i, k]
                y0 = phi[j, 0, 0] * x0 + phi[j, 0, 1] * x1 + ga[j, 0] * p_prev + gb[j, 0] * p
                y1 = phi[j, 1, 0] * x0 + phi[j, 1, 1] * x1 + ga[j, 1] * p_prev + gb[j, 1] * p
                x0, x1, p_prev = y0, y1, p
                q[j, k] = x0
        return q

    def simulate(f_hz, zeta, shapes, in_dofs, u, fs):
        h = 1.0 / fs
        disc = [foh_mode(2 * np.pi * f, z, h) for f, z in zip(f_hz, zeta)]
        phi = np.array([d[0] for d in disc])
        ga = np.array([d[1] for d in disc])
        gb = np.array([d[2] for d in disc])
        return run(phi, ga, gb, np.ascontiguousarray(shapes[in_dofs, :].T), u)

    return simulate


def modal_case(steps, repeat, with_lsim):
    rng = np.random.default_rng(0)
    nm, n_dofs, m = 30, 120, 4
    f_hz = np.sort(rng.uniform(5.0, 200.0, nm))
    zeta = np.full(nm, 0.01)
    shapes = rng.normal(size=(n_dofs, nm)) * 0.05
    in_dofs = [3, 17, 60, 101]
    fs = 2000.0
    u = rng.normal(size=(m, steps))
    modes = (f_hz, shapes)

    t_pf, r = best_time(
        lambda: pf.simulate_modal(modes, u, fs_hz=fs, damping=zeta, input_dofs=in_dofs), repeat
    )
    t_pf_out, _ = best_time(
        lambda: pf.simulate_modal(modes, u, fs_hz=fs, damping=zeta, input_dofs=in_dofs,
                                  output_dofs=[0, 40, 80, 119], outputs=("acceleration",)),
        repeat,
    )
    peer = numba_peer()
    peer(f_hz, zeta, shapes, in_dofs, u[:, :1000], fs)  # compile outside the timing
    t_nb, q_nb = best_time(lambda: peer(f_hz, zeta, shapes, in_dofs, u, fs), repeat)
    print(f"30 modes x {steps:.0e} steps, 4 inputs, modal coordinates out")
    print(f"  packfatigue simulate_modal        {t_pf:8.3f} s")
    print(f"  packfatigue + 4 accelerations     {t_pf_out:8.3f} s")
    print(f"  numba per-mode recursion          {t_nb:8.3f} s   ratio {t_nb / t_pf:6.2f}x"
          f"   max diff {rel(r.modal, q_nb):.1e}")
    if with_lsim:
        w = 2 * np.pi * f_hz
        a = np.block([[np.zeros((nm, nm)), np.eye(nm)],
                      [-np.diag(w**2), -np.diag(2 * zeta * w)]])
        b = np.vstack([np.zeros((nm, m)), shapes[in_dofs, :].T])
        c = np.hstack([np.eye(nm), np.zeros((nm, nm))])
        d = np.zeros((nm, m))
        t = np.arange(steps) / fs
        t0 = time.perf_counter()
        _, y_ls, _ = scipy.signal.lsim((a, b, c, d), u.T, t, interp=True)
        t_ls = time.perf_counter() - t0
        print(f"  scipy.signal.lsim (FOH)           {t_ls:8.3f} s   ratio {t_ls / t_pf:6.1f}x"
              f"   max diff {rel(r.modal, y_ls.T):.1e}")


def chain(n_mass=40, m_in=8, seed=1):
    """A chain of masses with springs and non-proportional dampers, fixed
    at one end: 2 n_mass states, forces on m_in masses, m_in
    displacement outputs."""
    rng = np.random.default_rng(seed)
    mass = rng.uniform(1.0, 20.0, n_mass)
    k = rng.uniform(1e5, 1e6, n_mass)
    c = rng.uniform(5.0, 300.0, n_mass)
    kk = np.zeros((n_mass, n_mass))
    cm = np.zeros((n_mass, n_mass))
    for i in range(n_mass):
        kk[i, i] += k[i]
        cm[i, i] += c[i]
        if i + 1 < n_mass:
            kk[i, i] += k[i + 1]
            kk[i, i + 1] = kk[i + 1, i] = -k[i + 1]
            cm[i, i] += c[i + 1]
            cm[i, i + 1] = cm[i + 1, i] = -c[i + 1]
    mi = np.diag(1 / mass)
    a = np.block([[np.zeros((n_mass, n_mass)), np.eye(n_mass)], [-mi @ kk, -mi @ cm]])
    at = np.linspace(0, n_mass - 1, m_in).astype(int)
    b = np.zeros((2 * n_mass, m_in))
    b[n_mass + at, np.arange(m_in)] = 1 / mass[at]
    cc = np.zeros((m_in, 2 * n_mass))
    cc[np.arange(m_in), at] = 1.0
    return a, b, cc, np.zeros((m_in, m_in))


def coupled_case(steps, repeat, with_lsim):
    a, b, c, d = chain()
    fs = 2000.0
    rng = np.random.default_rng(2)
    u = rng.normal(size=(b.shape[1], steps)) * 100.0
    t_pf, r = best_time(lambda: pf.simulate_lti(a, b, c, d, u, fs_hz=fs), repeat)
    f_top = np.abs(np.linalg.eigvals(a).imag).max() / 2 / np.pi
    print(f"coupled {a.shape[0]} states, {b.shape[1]} inputs x {steps:.0e} steps "
          f"(modes up to {f_top:.0f} Hz)")
    print(f"  packfatigue simulate_lti ({r.method}, cond {r.condition:.1e}) {t_pf:8.3f} s")
    t_full, r_full = best_time(
        lambda: pf.simulate_lti(a, b, c, d, u, fs_hz=fs, method="full"), 1
    )
    print(f"  packfatigue simulate_lti (full)           {t_full:8.3f} s"
          f"   max diff {rel(r.outputs, r_full.outputs):.1e}")
    if with_lsim:
        t = np.arange(steps) / fs
        t0 = time.perf_counter()
        _, y_ls, _ = scipy.signal.lsim((a, b, c, d), u.T, t, interp=True)
        t_ls = time.perf_counter() - t0
        print(f"  scipy.signal.lsim (FOH)                   {t_ls:8.3f} s   ratio "
              f"{t_ls / t_pf:6.1f}x (full: {t_ls / t_full:5.1f}x)   max diff "
              f"{rel(r.outputs, y_ls.T):.1e}")
    n_road = int(10 * fs)
    t_road, _ = best_time(lambda: pf.simulate_lti(a, b, c, d, u[:, :n_road], fs_hz=fs), repeat)
    print(f"  one 10 s road at {fs:.0f} Hz ({n_road} steps)        {t_road * 1e3:8.1f} ms")
    # ten samples of input, then silence: the states decay towards zero
    quiet = np.where(np.arange(steps) < 10, u, 0.0)
    t_q, _ = best_time(lambda: pf.simulate_lti(a, b, c, d, quiet, fs_hz=fs), repeat)
    print(f"  same, input zero after 10 samples (decay)  {t_q:8.3f} s   ({t_q / t_pf:.2f}x the noise case)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-lsim", action="store_true", help="skip the (slow) lsim runs")
    args = ap.parse_args()
    modal_case(args.steps, args.repeat, not args.no_lsim)
    coupled_case(args.steps, args.repeat, not args.no_lsim)


if __name__ == "__main__":
    main()

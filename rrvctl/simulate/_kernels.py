"""Compiled time-step kernels (numba): Newmark average acceleration and Zhai's explicit method.

Both integrate, in deviations ``y`` from the static equilibrium,

    M y'' + C y' + K y = F_a f_act - B^T (P(delta0 + B y + eta) - P0)

with ``P`` the Hertz law (or its linearisation ``P0 + k_H (delta - delta0)`` for the linear
model), a discrete linear controller in the loop (zero-order hold at its sample time, command
saturation and a computation delay of whole samples), the actuator servos integrated exactly over
each step with the applied command held (:func:`_actuator_step`), and bump stops across the
secondary suspensions beyond the stroke limit (:func:`_bump_stop`). Sparse matrices arrive as CSR
triplets (Newmark's ``M`` and ``C`` on one pattern, :func:`merge_ell`); ``K_eff`` (Newmark) and
``M`` (Zhai) as lower band Cholesky factors of the bandwidth-reduced (RCM) ordering. The
triangular sweeps are compiled with floating-point contraction (fused multiply-adds: round-off
differs in the last bits, and the recurrences wait on one instruction per row instead of two).

Each call runs the steps ``k0 .. k1 - 1`` of a run with the wheel inputs ``eta[:, j]`` of steps
``k0 + j``, ``j = 0 .. k1 - k0`` (and the sensor noise ``meas_noise[:, j]`` added to the
measurements of a controller sample at step ``k0 + j``, or an empty array), so the run streams its
inputs in chunks and its memory does not grow with the duration. Everything a step leaves for the
next lives in in/out arrays the caller keeps across chunks: ``y, v, a``, ``carry`` (the controller
state, the last command, the actuator forces, the integrator's own: Newmark's compressions, Zhai's
previous acceleration, then the servo states, the delayed commands, the applied command, the
anti-aliasing filter states and the measured signals they were last driven by),
``loss`` (the contact-loss state and intervals), the record buffer ``rows`` and the running
``peaks`` and sums of squares. The call with ``k0 = 0`` records the initial state; a run over
chunks does the same floating-point operations in the same order as one call over all steps, so
its results are bit-identical. The caller closes the loss intervals still open at the end
(:func:`_close_loss`).

Both kernels take ``(dt, k0, k1, matrices, contact, eta, meas_noise, loop, state)`` (Newmark
also the frame, ``moving``), the inputs grouped in tuples:

- ``contact = (B, delta0, P0, k_H, G, linear, c, rail_rows)``: the contact rows, static Hertz
  compressions [m] and wheel loads [N], the linearised Hertz stiffnesses [N/m], the Hertz
  constant [m/N^(2/3)], the contact law, the rail's compliance under each wheel beyond the
  rows' nodal interpolation [m/N] (:func:`rrvctl.model.track.bubble_compliance`, in series
  with the Hertz spring: :func:`series_law`) and the recorded rows of ``contact<w>.rail_z``
  that it corrects (:func:`_record`; empty in the moving frame, which writes them itself);
- ``loop = (F_a, (A, B, C, D), meas, limit, servo, (bump_limit, bump_k), out, record_every,
  max_disp, control_every, antialias)``: the actuator map, the discrete controller, its
  measurement rows (a CSR triplet over ``[y, v, a]``), the command limit [N], the servo's
  exact step ``(Phi, Gamma, C, D)`` (:func:`_actuator_step`), the bump stops [m, N/m], the
  recorded rows, the record interval [steps], the divergence limit [m], the controller's
  sample [steps] and the anti-aliasing filters ``(Phi, G0, G1, C_F, pass, X0)``
  (:func:`_antialias_step`, :func:`_antialias_read`, empty arrays without filters);
- ``state = (y, v, a, carry, loss, rows, peaks, sumsq)``: the in/out arrays above.

Status codes (the first of the returned ``(status, steps_done, fail_dof)``): 0 success,
1 divergence (a displacement beyond the limit or not finite), 2 the contact iteration did not
converge.
"""

from __future__ import annotations

import numba
import numpy as np

from .._jit import jit_cache
from ..model.track import bubble_compliance

_JIT = {"cache": jit_cache(__file__), "nogil": True, "fastmath": False}


@numba.njit(**_JIT)
def csr_matvec(indptr, indices, data, x, out):
    """``out = A @ x`` for a CSR matrix."""
    for i in range(out.size):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            s += data[k] * x[indices[k]]
        out[i] = s


@numba.njit(**_JIT)
def merge_ell(a_ptr, a_idx, a_val, b_ptr, b_idx, b_val):
    """Two CSR matrices (sorted indices) on the union of their non-zero patterns, in ELL
    layout: ``(idx, a, b)`` of shape ``(n, width)``, ``width`` the longest row.

    Explicit zeros are dropped, each row keeps the column order and short rows are padded with
    zero terms, so ``sum_m a[i, m] x[idx[i, m]]`` adds the non-zero terms of ``A x`` in the
    order of its CSR product; every row runs the same trip count (no branch mispredicted on
    the row lengths).
    """
    n = a_ptr.size - 1
    cap = a_ptr[n] + b_ptr[n]
    ptr = np.zeros(n + 1, dtype=np.int64)
    idx = np.zeros(cap, dtype=np.int64)
    va = np.zeros(cap)
    vb = np.zeros(cap)
    k = 0
    for i in range(n):
        p, q = a_ptr[i], b_ptr[i]
        while p < a_ptr[i + 1] or q < b_ptr[i + 1]:
            ja = a_idx[p] if p < a_ptr[i + 1] else -1
            jb = b_idx[q] if q < b_ptr[i + 1] else -1
            if jb < 0 or (ja >= 0 and ja < jb):
                j, x, y = ja, a_val[p], 0.0
                p += 1
            elif ja < 0 or jb < ja:
                j, x, y = jb, 0.0, b_val[q]
                q += 1
            else:
                j, x, y = ja, a_val[p], b_val[q]
                p += 1
                q += 1
            if x != 0.0 or y != 0.0:
                idx[k] = j
                va[k] = x
                vb[k] = y
                k += 1
        ptr[i + 1] = k
    width = 0
    for i in range(n):
        width = max(width, ptr[i + 1] - ptr[i])
    # rows padded to one width with zero terms (on the row's own column): a fixed trip count
    ell_idx = np.zeros((n, width), dtype=np.int64)
    ell_a = np.zeros((n, width))
    ell_b = np.zeros((n, width))
    for i in range(n):
        for m in range(width):
            k = ptr[i] + m
            if k < ptr[i + 1]:
                ell_idx[i, m] = idx[k]
                ell_a[i, m] = va[k]
                ell_b[i, m] = vb[k]
            else:
                ell_idx[i, m] = i
    return ell_idx, ell_a, ell_b


@numba.njit(**_JIT)
def _dense_to_csr(matrix):
    """CSR triplet of the non-zeros of a small dense matrix (the contact rows)."""
    rows, cols = matrix.shape
    ptr = np.zeros(rows + 1, dtype=np.int64)
    for i in range(rows):
        ptr[i + 1] = ptr[i] + np.count_nonzero(matrix[i])
    idx = np.zeros(ptr[-1], dtype=np.int64)
    val = np.zeros(ptr[-1])
    k = 0
    for i in range(rows):
        for j in range(cols):
            if matrix[i, j] != 0.0:
                idx[k] = j
                val[k] = matrix[i, j]
                k += 1
    return ptr, idx, val


_WIDTHS = (6, 8, 12, 16)
"""Band widths the triangular sweeps are compiled for (compile-time trip counts): a band of
``bw`` takes the first of these that holds it (padded with zeros, which add exactly nothing),
wider ones the generic loops. RCM gives 6 up to ~40 sleepers, 8 up to ~160, 12 at 320."""

_INLINE = {**_JIT, "inline": "always"}
_SWEEP = {**_JIT, "fastmath": {"contract"}}


@numba.njit(**_JIT)
def band_rows(lb):
    """Row layouts of a lower band Cholesky factor ``lb[i - j, j] = L[i, j]`` for
    :func:`band_solve`, ``w`` columns (the first of :data:`_WIDTHS` at least ``bw``, else
    ``bw``): ``fwd[i, w - d] = L[i, i - d]`` and ``back[i, d - 1] = L[i + d, i]`` for
    ``d = 1 .. bw``, and the reciprocal diagonal."""
    bw = lb.shape[0] - 1
    n = lb.shape[1]
    w = bw
    for width in _WIDTHS[::-1]:
        if bw <= width:
            w = width
    fwd = np.zeros((n, w))
    back = np.zeros((n, w))
    inv = np.zeros(n)
    for i in range(n):
        inv[i] = 1.0 / lb[0, i]
        for k in range(max(0, i - bw), i):
            fwd[i, w - (i - k)] = lb[i - k, k]
        for k in range(i + 1, min(n, i + bw + 1)):
            back[i, k - i - 1] = lb[k - i, i]
    return fwd, back, inv


@numba.njit(**_INLINE)
def _forward_row(w, i, acc, fwd, inv, xp):
    """Row ``i`` of the forward sweep from ``acc = b[i]``: older terms first, the previous
    row's last, so the recurrence (the critical path of a time step) waits on one multiply-add
    per row. Inlined, a literal ``w`` is a compile-time trip count."""
    for k in range(w - 1):
        acc -= fwd[i, k] * xp[i + k]
    xp[w + i] = (acc - fwd[i, w - 1] * xp[w + i - 1]) * inv[i]


@numba.njit(**_INLINE)
def _back_sweep(w, back, inv, xp):
    for i in range(inv.size - 1, -1, -1):
        acc = xp[w + i]
        for k in range(w - 1, 0, -1):
            acc -= back[i, k] * xp[w + i + 1 + k]
        xp[w + i] = (acc - back[i, 0] * xp[w + i + 1]) * inv[i]


@numba.njit(**_SWEEP)
def band_back(back, inv, xp):
    """The backward sweep of :func:`band_solve` (``L^T x = z``), in place on ``xp``."""
    w = back.shape[1]
    if w == 6:
        _back_sweep(6, back, inv, xp)
    elif w == 8:
        _back_sweep(8, back, inv, xp)
    elif w == 12:
        _back_sweep(12, back, inv, xp)
    elif w == 16:
        _back_sweep(16, back, inv, xp)
    else:
        _back_sweep(w, back, inv, xp)


@numba.njit(**_INLINE)
def _forward_sweep(w, fwd, inv, b, xp):
    for i in range(b.size):
        _forward_row(w, i, b[i], fwd, inv, xp)


@numba.njit(**_SWEEP)
def band_solve(fwd, back, inv, b, xp):
    """Solve ``L L^T x = b`` with ``L`` in the layouts of :func:`band_rows`.

    ``x[i]`` is written to ``xp[w + i]``; ``xp`` has ``n + 2 w`` entries whose first and last
    ``w`` stay zero (so every row runs the same ``w`` terms).
    """
    w = fwd.shape[1]
    if w == 6:
        _forward_sweep(6, fwd, inv, b, xp)
    elif w == 8:
        _forward_sweep(8, fwd, inv, b, xp)
    elif w == 12:
        _forward_sweep(12, fwd, inv, b, xp)
    elif w == 16:
        _forward_sweep(16, fwd, inv, b, xp)
    else:
        _forward_sweep(w, fwd, inv, b, xp)
    band_back(back, inv, xp)


@numba.njit(**_INLINE)
def _rhs_forward_sweep(w, mc_idx, mc_m, mc_c, tmp, tmp2, f_a, f_act, fwd, inv, xp):
    f0 = f_act[0]
    f1 = f_act[1]
    for i in range(tmp.size):
        s_m = 0.0
        s_c = 0.0
        for k in range(mc_idx.shape[1]):
            j = mc_idx[i, k]
            s_m += mc_m[i, k] * tmp[j]
            s_c += mc_c[i, k] * tmp2[j]
        _forward_row(w, i, s_m + (s_c + f_a[i, 0] * f0 + f_a[i, 1] * f1), fwd, inv, xp)


@numba.njit(**_SWEEP)
def rhs_forward(mc_idx, mc_m, mc_c, tmp, tmp2, f_a, f_act, fwd, inv, xp):
    """Newmark's right-hand side ``M tmp + C tmp2 + F_a f_act`` (``M``, ``C`` in the layout
    of :func:`merge_ell`) fused with the forward sweep of :func:`band_solve`: the same
    operations in the same order as the products, then the sweep, but each row's products do
    not depend on the recurrence, so they run in its shadow."""
    w = fwd.shape[1]
    if w == 6:
        _rhs_forward_sweep(6, mc_idx, mc_m, mc_c, tmp, tmp2, f_a, f_act, fwd, inv, xp)
    elif w == 8:
        _rhs_forward_sweep(8, mc_idx, mc_m, mc_c, tmp, tmp2, f_a, f_act, fwd, inv, xp)
    elif w == 12:
        _rhs_forward_sweep(12, mc_idx, mc_m, mc_c, tmp, tmp2, f_a, f_act, fwd, inv, xp)
    elif w == 16:
        _rhs_forward_sweep(16, mc_idx, mc_m, mc_c, tmp, tmp2, f_a, f_act, fwd, inv, xp)
    else:
        _rhs_forward_sweep(w, mc_idx, mc_m, mc_c, tmp, tmp2, f_a, f_act, fwd, inv, xp)


@numba.njit(**_JIT)
def hertz(delta, g, out_force, out_stiffness):
    """Hertz force ``(delta/G)^1.5`` and tangent stiffness, zero for ``delta <= 0``."""
    for i in range(delta.size):
        if delta[i] > 0.0:
            r = np.sqrt(delta[i] / g)
            out_force[i] = r * r * r
            out_stiffness[i] = 1.5 * r / g
        else:
            out_force[i] = 0.0
            out_stiffness[i] = 0.0


@numba.njit(**_JIT)
def contact_law(delta, delta0, p0, k_h, g, linear, force, stiffness):
    """Contact force change ``P - P0`` [N] and its tangent, nonlinear or linearised."""
    if linear:
        for i in range(delta.size):
            force[i] = k_h[i] * (delta[i] - delta0[i])
            stiffness[i] = k_h[i]
    else:
        hertz(delta, g, force, stiffness)
        for i in range(delta.size):
            force[i] -= p0[i]


@numba.njit(**_JIT)
def series_law(trial, delta0, p0, k_h, g, linear, compliance, delta, force, stiffness):
    """:func:`contact_law` with the compliance ``c`` in series: the compressions ``delta``
    with ``delta = trial - c (P(delta) - P0)`` (``trial``: the compressions at the force
    ``P0``), by Newton's method on each contact (the residual increases and is convex in
    ``delta``: monotone after one step; one step for the linearised law); ``c = 0``: none."""
    for i in range(trial.size):
        delta[i] = trial[i]
    contact_law(delta, delta0, p0, k_h, g, linear, force, stiffness)
    for i in range(trial.size):
        c = compliance[i]
        if c == 0.0:
            continue
        for _ in range(60):
            step = (delta[i] - trial[i] + c * force[i]) / (1.0 + c * stiffness[i])
            delta[i] -= step
            if linear:
                force[i] = k_h[i] * (delta[i] - delta0[i])
            elif delta[i] > 0.0:
                r = np.sqrt(delta[i] / g)
                force[i] = r * r * r - p0[i]
                stiffness[i] = 1.5 * r / g
            else:
                force[i] = -p0[i]
                stiffness[i] = 0.0
            if abs(step) <= 1e-14 * (abs(delta0[i]) + abs(delta[i])):
                break


@numba.njit(**_JIT)
def _merit(delta, d, s_inv, p0, g, delta0, k_h, linear):
    """Convex potential whose minimum solves the implicit contact equations."""
    n = delta.size
    phi = 0.0
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += s_inv[i, j] * (delta[j] - d[j])
        phi += 0.5 * (delta[i] - d[i]) * s
    g15 = g * np.sqrt(g)  # g^1.5 and delta^2.5 by square roots: pow costs several times more
    for i in range(n):
        if linear:
            phi += 0.5 * k_h[i] * (delta[i] - delta0[i]) ** 2
        else:
            if delta[i] > 0.0:
                phi += 0.4 * delta[i] * delta[i] * np.sqrt(delta[i]) / g15
            phi -= p0[i] * delta[i]
    return phi


@numba.njit(**_JIT)
def _spd_solve(jac, rhs, out):
    """``out = jac^-1 rhs`` for a small symmetric positive definite ``jac`` (Cholesky, in
    place on ``jac``): no allocation and no LAPACK call, which dominate at size 4."""
    _spd_factor(jac)
    _spd_substitute(jac, rhs, out)


@numba.njit(**_JIT)
def _spd_factor(jac):
    """The lower Cholesky factor of a small symmetric positive definite ``jac``, in place."""
    n = jac.shape[0]
    for j in range(n):
        s = jac[j, j]
        for k in range(j):
            s -= jac[j, k] * jac[j, k]
        jac[j, j] = np.sqrt(s)
        for i in range(j + 1, n):
            s = jac[i, j]
            for k in range(j):
                s -= jac[i, k] * jac[j, k]
            jac[i, j] = s / jac[j, j]


@numba.njit(**_JIT)
def _spd_substitute(factor, rhs, out):
    """``out = (L L^T)^-1 rhs`` with the factor ``L`` of :func:`_spd_factor`."""
    n = rhs.size
    for i in range(n):
        s = rhs[i]
        for k in range(i):
            s -= factor[i, k] * out[k]
        out[i] = s / factor[i, i]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, n):
            s -= factor[k, i] * out[k]
        out[i] = s / factor[i, i]


@numba.njit(**_JIT)
def solve_contact(d, s_inv, delta0, p0, k_h, g, linear, delta, force, stiffness, tol, work):
    """Compressions ``delta`` with ``S^-1 (delta - d) + P(delta) - P0 = 0``.

    Damped Newton on the convex potential ``1/2 (delta-d)^T S^-1 (delta-d) + sum U(delta_i)``,
    from the ``delta`` passed in (the previous step's). ``work`` is scratch of shape
    ``(n + 4, n)``. Returns the iterations, or -1.
    """
    n = d.size
    jac = work[:n]
    grad = work[n]
    step = work[n + 1]
    trial = work[n + 2]
    for iteration in range(60):
        contact_law(delta, delta0, p0, k_h, g, linear, force, stiffness)
        for i in range(n):
            s = force[i]
            for j in range(n):
                s += s_inv[i, j] * (delta[j] - d[j])
                jac[i, j] = s_inv[i, j]
            grad[i] = -s
            jac[i, i] += stiffness[i]
        # s_inv + diag(stiffness >= 0) is symmetric positive definite
        _spd_solve(jac, grad, step)
        size = 0.0
        slope = 0.0
        for i in range(n):
            size = max(size, abs(step[i]))
            slope -= grad[i] * step[i]  # grad . step with grad = -grad[i]
        if size <= tol:
            for i in range(n):
                delta[i] += step[i]
            contact_law(delta, delta0, p0, k_h, g, linear, force, stiffness)
            return iteration + 1
        phi = _merit(delta, d, s_inv, p0, g, delta0, k_h, linear)
        # Armijo backtracking; merit changes below its round-off count as no increase, so the
        # iteration cannot stall on steps the merit can no longer resolve.
        slack = 1e-12 * (abs(phi) + 1.0)
        alpha = 1.0
        for _ in range(40):
            for i in range(n):
                trial[i] = delta[i] + alpha * step[i]
            target = phi + 1e-4 * alpha * slope + slack
            if _merit(trial, d, s_inv, p0, g, delta0, k_h, linear) <= target:
                break
            alpha *= 0.5
        for i in range(n):
            delta[i] += alpha * step[i]
    return -1


@numba.njit(**_JIT)
def _controller_step(ctrl_a, ctrl_b, ctrl_c, ctrl_d, xc, meas, limit, cmd, queue, applied):
    """Zero-order-hold controller, command saturation and computation delay, in place.

    ``cmd`` becomes the new saturated command; ``applied`` the command the servos receive
    from now to the next sample: ``cmd`` itself without delay, else the one ``queue.shape[0]``
    samples old (``queue`` holds the commands not yet applied, newest first).
    """
    cmd[:] = ctrl_c @ xc + ctrl_d @ meas
    if ctrl_a.shape[0] > 0:
        xc[:] = ctrl_a @ xc + ctrl_b @ meas
    for j in range(cmd.size):
        if limit > 0.0:
            cmd[j] = min(max(cmd[j], -limit), limit)
    d = queue.shape[0]
    if d == 0:
        for j in range(cmd.size):
            applied[j] = cmd[j]
    else:
        for j in range(cmd.size):
            applied[j] = queue[d - 1, j]
        for r in range(d - 1, 0, -1):
            for j in range(cmd.size):
                queue[r, j] = queue[r - 1, j]
        for j in range(cmd.size):
            queue[0, j] = cmd[j]


@numba.njit(**_JIT)
def _antialias_read(aaf_c, aaf_pass, xf, meas):
    """The sampled measurements, in place: ``meas`` holds the signals at the sampling instant,
    and becomes the anti-aliasing filter outputs ``C_F x_f`` on the filtered channels (the
    others, ``aaf_pass = 1``, pass as they are)."""
    for i in range(meas.size):
        s = aaf_pass[i] * meas[i]
        for k in range(xf.size):
            s += aaf_c[i, k] * xf[k]
        meas[i] = s


@numba.njit(**_JIT)
def _antialias_step(loop, carry, y, v, a, raw):
    """The analogue anti-aliasing filters over the step just taken, in place (both integrators).

    ``raw`` becomes the measured signals at the step's end (``y, v, a``); the filters' update
    is exact for signals linear over the step (first-order hold), ``x_f+ = Phi x_f + G0 m_k +
    G1 m_k+1``; then ``raw_prev = raw`` (``carry[7]``, ``carry[8]``). Nothing without filters.
    """
    aaf_phi, aaf_g0, aaf_g1 = loop[10][:3]
    if aaf_phi.shape[0] == 0:
        return
    meas_ptr, meas_idx, meas_val = loop[2]
    xf, raw_prev = carry[7], carry[8]
    _rows_yva(meas_ptr, meas_idx, meas_val, y.size, y, v, a, raw)
    xf[:] = aaf_phi @ xf + aaf_g0 @ raw_prev + aaf_g1 @ raw
    raw_prev[:] = raw


@numba.njit(**_JIT)
def _sample(loop, carry, y, v, a, meas_noise, col, meas):
    """The controller's sample at the start of a step, in place (both integrators).

    ``meas`` becomes the measurements of the state ``y, v, a`` as the converter reads them
    (through the anti-aliasing filters where there are any, :func:`_antialias_read`), plus
    column ``col`` of ``meas_noise`` where it has columns; then :func:`_controller_step` on
    them updates ``carry``'s controller state, command, delay queue and applied command.
    """
    ctrl, meas_rows, limit = loop[1:4]
    ctrl_a, ctrl_b, ctrl_c, ctrl_d = ctrl
    meas_ptr, meas_idx, meas_val = meas_rows
    aaf_phi, aaf_c, aaf_pass = loop[10][0], loop[10][3], loop[10][4]
    xc, cmd, queue, applied, xf = carry[0], carry[1], carry[5], carry[6], carry[7]
    _rows_yva(meas_ptr, meas_idx, meas_val, y.size, y, v, a, meas)
    if aaf_phi.shape[0] > 0:  # the converter samples the anti-aliasing filters
        _antialias_read(aaf_c, aaf_pass, xf, meas)
    if meas_noise.shape[1] > 0:  # sensor noise of this sample
        for i in range(meas.size):
            meas[i] += meas_noise[i, col]
    _controller_step(ctrl_a, ctrl_b, ctrl_c, ctrl_d, xc, meas, limit, cmd, queue, applied)


@numba.njit(**_JIT)
def _actuator_step(act_phi, act_gam, act_c, act_d, xa, applied, f_act):
    """Servo states over one time step with the applied command held (exact ZOH), in place.

    ``xa+ = Phi xa + Gamma u``, ``f = C xa+`` (``act_d u`` for the ideal servo, no state):
    ``f_act`` is the force at the end of the step, where the integrators need it.
    """
    n1 = act_phi.shape[0]
    for j in range(2):
        if n1 == 0:
            f_act[j] = act_d * applied[j]
            continue
        if n1 == 1:
            x0 = act_phi[0, 0] * xa[j, 0] + act_gam[0] * applied[j]
            xa[j, 0] = x0
            f_act[j] = act_c[0] * x0
        else:
            x0 = act_phi[0, 0] * xa[j, 0] + act_phi[0, 1] * xa[j, 1] + act_gam[0] * applied[j]
            x1 = act_phi[1, 0] * xa[j, 0] + act_phi[1, 1] * xa[j, 1] + act_gam[1] * applied[j]
            xa[j, 0] = x0
            xa[j, 1] = x1
            f_act[j] = act_c[0] * x0 + act_c[1] * x1


@numba.njit(**_JIT)
def _bump_stop(f_a, y, bump_limit, bump_k, f_act, bump, f_total):
    """Bump-stop forces across the secondary suspensions and the total actuator-line force.

    The stroke of suspension ``j`` is ``f_a[:, j] . y`` (the actuator acts along it); beyond
    ``+-bump_limit`` a spring ``bump_k`` resists the excess: ``bump = -k (s -+ limit)``.
    """
    for j in range(2):
        b = 0.0
        if bump_k > 0.0:
            s = 0.0
            for i in range(y.size):
                s += f_a[i, j] * y[i]
            if s > bump_limit:
                b = -bump_k * (s - bump_limit)
            elif s < -bump_limit:
                b = -bump_k * (s + bump_limit)
        bump[j] = b
        f_total[j] = f_act[j] + b


@numba.njit(**_JIT)
def _rows_yva(ptr, idx, val, n, y, v, a, out):
    """``out = R @ [y, v, a]`` for CSR rows ``R`` over the stacked state (3 n columns)."""
    for i in range(ptr.size - 1):
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if j < n:
                s += val[k] * y[j]
            elif j < 2 * n:
                s += val[k] * v[j - n]
            else:
                s += val[k] * a[j - 2 * n]
        out[i] = s


N_EXTRA = 14
"""Non-linear signals recorded after the linear rows (``EXTRA_SIGNALS`` of the caller)."""


@numba.njit(**_JIT)
def _extras(p0, force, eta_now, f_act, cmd, bump, extra):
    """The non-linear signals: total contact forces, irregularities, actuator forces and
    commands, bump-stop forces."""
    for w in range(4):
        extra[w] = p0[w] + force[w]
        extra[4 + w] = eta_now[w]
    extra[8] = f_act[0]
    extra[9] = f_act[1]
    extra[10] = cmd[0]
    extra[11] = cmd[1]
    extra[12] = bump[0]
    extra[13] = bump[1]


@numba.njit(**_JIT)
def _end_interval(w, t_end, loss_start, intervals, n_intervals):
    """Close wheel ``w``'s open contact-loss interval at ``t_end`` [s] (counted, and kept while
    the buffer has room)."""
    k = n_intervals[w]
    if k < intervals.shape[1]:
        intervals[w, k, 0] = loss_start[w]
        intervals[w, k, 1] = t_end
    n_intervals[w] += 1


@numba.njit(**_JIT)
def _close_loss(in_loss, loss_start, intervals, n_intervals, t_end):
    """Close the contact-loss intervals still open at the end of the run."""
    for w in range(4):
        if in_loss[w]:
            _end_interval(w, t_end, loss_start, intervals, n_intervals)


@numba.njit(**_JIT)
def _record(out_rows, yva, n, y, v, a, extra, row, col, peaks, sumsq, record, rail):
    """Evaluate recorded signals (CSR rows over [y, v, a], then ``extra``); track peaks.

    ``rail = (rows, c, P0)``: the records of ``contact<w>.rail_z`` (the nodal interpolation in
    ``out``) less the rail's deflection ``c (P - P0)`` under the wheel beyond it (an empty
    ``rows``: none)."""
    out_ptr, out_idx, out_val = out_rows
    n_lin = out_ptr.size - 1
    _rows_yva(out_ptr, out_idx, out_val, n, y, v, a, yva)
    for i in range(extra.size):
        yva[n_lin + i] = extra[i]
    rail_rows, compliance, p0 = rail
    for w in range(rail_rows.size):
        yva[rail_rows[w]] -= compliance[w] * (extra[w] - p0[w])
    for i in range(yva.size):
        m = abs(yva[i])
        if m > peaks[i]:
            peaks[i] = m
        sumsq[i] += yva[i] * yva[i]
        if record:
            row[i, col] = yva[i]


@numba.njit(**_JIT)
def _diverged(y, limit):
    """The first DOF beyond ``limit`` or not finite, -1 if none: one pass without a branch
    (it vectorises), the search only when one is."""
    bad = False
    for i in range(y.size):
        bad |= not abs(y[i]) <= limit  # NaN compares false
    if bad:
        for i in range(y.size):
            if not abs(y[i]) <= limit:
                return i
    return -1


@numba.njit(**_JIT)
def _track_loss(force_total, t, in_loss, loss_start, intervals, n_intervals, loss_time, dt):
    for w in range(force_total.size):
        lost = force_total[w] <= 0.0
        if lost:
            loss_time[w] += dt
        if lost and not in_loss[w]:
            in_loss[w] = True
            loss_start[w] = t
        elif not lost and in_loss[w]:
            in_loss[w] = False
            _end_interval(w, t, loss_start, intervals, n_intervals)


# --------------------------------------------------------------------------------------------
# the integrators


@numba.njit(**_JIT)
def _begin(eta0, contact, delta, loop, state):
    """The first chunk's start: the contact forces and record 0 at the initial state
    (``delta``: the compressions, written), and the anti-aliasing filters in steady state on
    the initial signals."""
    bmat, delta0, p0, k_h, hertz_g, linear, compliance, rail_rows = contact
    y, v, a, carry, _, rows, peaks, sumsq = state
    cmd, f_act, xf, raw_prev = carry[1], carry[2], carry[7], carry[8]
    meas_ptr, meas_idx, meas_val = loop[2]
    aaf_x0 = loop[10][5]
    n = y.size
    force = np.zeros(4)
    stiffness = np.zeros(4)
    trial = delta0 + bmat @ y + eta0
    series_law(trial, delta0, p0, k_h, hertz_g, linear, compliance, delta, force, stiffness)
    extra = np.zeros(N_EXTRA)
    yva = np.zeros(peaks.size)
    _extras(p0, force, eta0, f_act, cmd, np.zeros(2), extra)
    rail = (rail_rows, compliance, p0)
    _record(loop[6], yva, n, y, v, a, extra, rows, 0, peaks, sumsq, True, rail)
    if loop[10][0].shape[0] > 0:
        _rows_yva(meas_ptr, meas_idx, meas_val, n, y, v, a, raw_prev)
        xf[:] = aaf_x0 @ raw_prev


_bubble = numba.njit(**_INLINE)(bubble_compliance)


@numba.njit(**_JIT)
def rail_shape(x, node_x, phi_coef, bending, out):
    """Deflection shape functions at rail position ``x`` [m] of the element holding it, into
    ``out`` (4); returns the element and the rail's compliance at ``x`` beyond them [m/N].
    The IIE functions of a Timoshenko rail with ``phi = phi_coef / h^2`` (``phi_coef = 12 EI /
    kappa G A``; 0: the Hermite cubics) and :func:`rrvctl.model.track.bubble_compliance`
    (``bending``: EI [N m^2]), the same as
    :meth:`rrvctl.model.track.TrackMatrices.rail_interpolation` and ``rail_compliance``."""
    n_el = node_x.size - 1
    lo, hi = 0, n_el
    while hi - lo > 1:  # node_x[lo] <= x < node_x[hi]
        mid = (lo + hi) // 2
        if node_x[mid] <= x:
            lo = mid
        else:
            hi = mid
    e = lo
    h = node_x[e + 1] - node_x[e]
    xi = (x - node_x[e]) / h
    phi = phi_coef / (h * h)
    c = 1.0 / (1.0 + phi)
    out[0] = c * (2.0 * xi**3 - 3.0 * xi**2 - phi * xi + 1.0 + phi)
    out[1] = c * h * (xi**3 - (2.0 + 0.5 * phi) * xi**2 + (1.0 + 0.5 * phi) * xi)
    out[2] = -c * (2.0 * xi**3 - 3.0 * xi**2 - phi * xi)
    out[3] = c * h * (xi**3 - (1.0 - 0.5 * phi) * xi**2 - 0.5 * phi * xi)
    return e, _bubble(xi, h, bending, phi)


@numba.njit(**_JIT)
def _spd_inverse(s, out, work):
    """``out = s^-1`` of a small symmetric positive definite ``s`` (``work``: scratch of
    shape ``(n + 2, n)``)."""
    n = s.shape[0]
    unit = work[n]
    col = work[n + 1]
    factor = work[:n]
    for i in range(n):
        for j in range(n):
            factor[i, j] = s[i, j]
    _spd_factor(factor)  # once: the columns are the solves of the unit vectors
    for k in range(n):
        for i in range(n):
            unit[i] = 0.0
        unit[k] = 1.0
        _spd_substitute(factor, unit, col)
        for i in range(n):
            out[i, k] = col[i]


@numba.njit(**_INLINE)
def _newmark_update(i, y_new, c, dt, gamma, y, v, a, tmp, tmp2):
    """DOF ``i`` to ``y_new``: Newmark's acceleration and velocity, and the vectors of the
    next step's ``M`` and ``C`` products (``c = (a0 .. a5)``)."""
    a0, a1, a2, a3, a4, a5 = c
    a_new = a0 * (y_new - y[i]) - a2 * v[i] - a3 * a[i]
    v_new = v[i] + dt * ((1.0 - gamma) * a[i] + gamma * a_new)
    v[i] = v_new
    a[i] = a_new
    y[i] = y_new
    tmp[i] = a0 * y_new + a2 * v_new + a3 * a_new
    tmp2[i] = a1 * y_new + a4 * v_new + a5 * a_new


@numba.njit(**_JIT)
def _force_step(m_inv_fa, act_d, applied, f_act, da):
    """The jump of the accelerations at a sample of the ideal actuator, into ``da``.

    The force held over the next step is the new one, ``act_d * applied``; the accelerations
    were found with the old one, ``f_act``: ``da = M^-1 F_a (f_new - f_old)``. Started from
    ``a + da``, each step sees a constant force, and the staircase of forces is integrated to
    second order in ``dt`` (a step over the sample instant that averages its two sides
    shifts every step of force by ``dt / 2``: first order). Returns False where the force
    does not change.
    """
    d0 = act_d * applied[0] - f_act[0]
    d1 = act_d * applied[1] - f_act[1]
    if d0 == 0.0 and d1 == 0.0:
        return False
    for i in range(da.size):
        da[i] = m_inv_fa[i, 0] * d0 + m_inv_fa[i, 1] * d1
    return True


@numba.njit(**_JIT)
def run_newmark(dt, k0, k1, matrices, contact, eta, meas_noise, loop, state, moving):
    """Newmark average acceleration (gamma = 1/2, beta = 1/4), contact solved each step, in
    the fixed frame or with the vehicle travelling along the rail (the frame: ``moving``).

    ``y_{n+1} = K_eff^-1 r - G (P - P0)``, ``G = K_eff^-1 B^T``: only the four contact forces
    are unknown, found from ``delta = d - S (P(delta) - P0)`` with ``S = B G``. The products
    ``M (a0 y + a2 v + a3 a)`` and ``C (a1 y + a4 v + a5 a)`` run inside the forward sweep
    (:func:`rhs_forward`), their vectors made in the previous step's update loop. At a
    sample of an ideal force the step starts from ``a + M^-1 F_a df`` (:func:`_force_step`).

    ``matrices = (mc_idx, mc_m, mc_c, keff_band, gmat, s_inv, contact_tol, m_inv_fa)``: ``M``
    and ``C`` (:func:`merge_ell`), the band Cholesky factor of ``K_eff``, ``G``, ``S^-1``, the
    tolerance on the compressions [m] and ``M^-1 F_a`` (:func:`_force_step`); ``contact``,
    ``loop`` and ``state``: see the module notes. Newmark's own ``carry[3]`` holds the
    compressions (the Newton warm start).

    The moving frame (``moving[5]``, the rail mesh, not empty): wheel ``w`` is at ``x_w(t) =
    x0_w + V t``; its contact row ``b_w(t)`` holds the shape functions of the element under it
    (:func:`rail_shape`), so the contact forces move across the elements and the sleepers. In
    deviations ``y`` from the static equilibrium ``q0`` at the start, ``M y'' + C y' + K y =
    B0^T P0 - B(t)^T P(B(t) (q0 + y) + eta)``: the start's static contact forces stay as a
    constant load ``f0 = B0^T P0``, and the contact forces ``P`` are total ones. ``G(t) =
    K_eff^-1 B(t)^T`` is made each step from the columns of ``K_eff^-1`` at the four DOFs of
    each wheel's element (four band solves when a wheel enters an element, cached) and at the
    wheelset DOFs (fixed): a low-rank update, so a step costs little more than the
    fixed-frame one and stays linear in the track length.

    ``moving = (q0, u0, colw, cols, elem, node_x, node_dofs, wheel_dofs, x0, speed, phi_coef,
    bending, rail0, rz_idx)``: ``u0 = K_eff^-1 f0``, ``colw[w] = K_eff^-1 e_wheel``, the
    column cache ``cols[w, j]`` of element ``elem[w]`` (wheel-major: each column is
    contiguous, so the update over the DOFs vectorises) (in/out, carried across chunks), the
    rail mesh and its DOF table (bandwidth-reduced order, -1 where constrained), the start
    positions ``x0`` [m], ``V`` [m/s], the shear parameter ``12 EI / kappa G A`` [m^2], EI
    [N m^2], the initial rail displacements under the wheels and the rows of
    ``contact<w>.rail_z``, which here is the rail displacement under the moving wheel less its
    value at the start. The rail's
    compliance under each wheel beyond the shape functions (:func:`rail_shape`) adds to the
    diagonal of ``S``: it is in series with the Hertz spring. The fixed frame: empty arrays.
    """
    # What the step itself uses is unpacked here, once a call. The controller's sample and the
    # anti-aliasing filters, shared with Zhai's kernel (_sample, _antialias_step), take `loop`
    # and `carry` whole: their arrays taken out each step cost nothing measurable.
    mc_idx, mc_m, mc_c, keff_band, gmat, s_inv, contact_tol, m_inv_fa = matrices
    bmat, delta0, p0, k_h, hertz_g, linear, compliance, rail_rows = contact
    rail = (rail_rows, compliance, p0)
    f_a, _, meas_rows, _, servo, bumps, out_rows, record_every = loop[:8]
    max_disp, control_every = loop[8:10]
    act_phi, act_gam, act_c, act_d = servo
    bump_limit, bump_k = bumps
    n_meas = meas_rows[0].size - 1
    n_out = out_rows[0].size - 1 + N_EXTRA
    y, v, a, carry, loss, rows, peaks, sumsq = state
    _, cmd, f_act, delta, xa, _, applied, _, _ = carry
    ideal_force = act_phi.shape[0] == 0 and n_meas > 0  # steps of force at the samples
    in_loss, loss_start, intervals, n_intervals, loss_time = loss
    q0, u0, colw, cols, elem, node_x, node_dofs, wheel_dofs, x0, speed, phi_coef = moving[:11]
    bending, rail0, rz = moving[11:]
    travel = node_x.size > 0  # the moving frame
    n = y.size
    beta, gamma = 0.25, 0.5
    a0 = 1.0 / (beta * dt * dt)
    a1 = gamma / (beta * dt)
    a2 = 1.0 / (beta * dt)
    a3 = 1.0 / (2.0 * beta) - 1.0
    a4 = gamma / beta - 1.0
    a5 = dt * (gamma / (2.0 * beta) - 1.0)
    coef = (a0, a1, a2, a3, a4, a5)
    da = np.zeros(n if ideal_force else 0)
    yva = np.zeros(n_out)
    extra = np.zeros(N_EXTRA)
    bump = np.zeros(2)
    f_total = np.zeros(2)
    tmp = a0 * y + a2 * v + a3 * a  # the next step's M and C products act on these
    tmp2 = a1 * y + a4 * v + a5 * a
    meas = np.zeros(n_meas)
    raw = np.zeros(n_meas)
    d = np.zeros(4)
    work = np.zeros((8, 4))
    b_ptr, b_idx, b_val = _dense_to_csr(bmat)
    k_fwd, k_back, k_inv = band_rows(keff_band)
    k_w = k_fwd.shape[1]
    k_pad = np.zeros(n + 2 * k_w)
    ylin = k_pad[k_w : k_w + n]
    force = np.zeros(4)
    stiffness = np.zeros(4)
    # The moving frame solves the contact in total compressions and forces (the Hertz law
    # itself, no reference state); the fixed frame in deviations from the static ones.
    zero4 = np.zeros(4)
    delta_ref = zero4 if travel else delta0
    p_ref = zero4 if travel else p0
    law_linear = linear and not travel
    unit_pad = np.zeros(n + 2 * k_w if travel else 0)
    unit = np.zeros(n if travel else 0)
    shape = np.zeros((4, 4))
    dofs = np.zeros((4, 4), dtype=np.int64)
    g_loc = np.zeros(5)
    s_mat = np.zeros((4, 4))
    s_sym = np.zeros((4, 4))
    bubble = np.zeros(4)

    if k0 == 0:
        _begin(eta[:, 0], contact, delta, loop, state)
        if travel:
            delta[:] = delta0 + eta[:, 0]
    for step in range(k0, k1):
        t_next = (step + 1) * dt
        col = step + 1 - k0  # column of step + 1 in this chunk's wheel inputs
        # controller on the measurements of the current step, held for its sample time
        if n_meas > 0 and step % control_every == 0:
            _sample(loop, carry, y, v, a, meas_noise, step - k0, meas)
            if ideal_force and _force_step(m_inv_fa, act_d, applied, f_act, da):
                for i in range(n):  # the step of force at the sample; M, C vectors follow a
                    a[i] += da[i]
                    tmp[i] += a3 * da[i]
                    tmp2[i] += a5 * da[i]
        # servo force at the end of the step, bump stops on the strokes at its start
        _actuator_step(act_phi, act_gam, act_c, act_d, xa, applied, f_act)
        _bump_stop(f_a, y, bump_limit, bump_k, f_act, bump, f_total)
        if travel:  # the contact points at the end of the step; a wheel entering an element:
            for w in range(4):  # its columns of K_eff^-1, into the cache
                x_w = x0[w] + speed * t_next
                e, bubble[w] = rail_shape(x_w, node_x, phi_coef, bending, shape[w])
                for j in range(4):
                    dofs[w, j] = node_dofs[e + j // 2, j % 2]
                if e != elem[w]:
                    elem[w] = e
                    for j in range(4):
                        dof = dofs[w, j]
                        if dof < 0:
                            cols[w, j] = 0.0
                            continue
                        unit[dof] = 1.0
                        band_solve(k_fwd, k_back, k_inv, unit, unit_pad)
                        unit[dof] = 0.0
                        cols[w, j] = unit_pad[k_w : k_w + n]
        # K_eff ylin = r = F_a f + M (a0 y + a2 v + a3 a) + C (a1 y + a4 v + a5 a), the product
        # fused with the forward sweep; tmp, tmp2 were made with y, v, a
        rhs_forward(mc_idx, mc_m, mc_c, tmp, tmp2, f_a, f_total, k_fwd, k_inv, k_pad)
        band_back(k_back, k_inv, k_pad)  # ylin: a view into k_pad
        if travel:  # the compressions without this step's forces, at the moving points
            for w in range(4):
                wd = wheel_dofs[w]
                s = eta[w, col] - (q0[wd] + ylin[wd] + u0[wd])
                for j in range(4):
                    dof = dofs[w, j]
                    if dof >= 0:
                        s += shape[w, j] * (q0[dof] + ylin[dof] + u0[dof])
                d[w] = s
            # S = B G: row w of B on column k of G = K_eff^-1 B^T, at wheel w's five DOFs
            for k in range(4):
                for w in range(4):
                    for m in range(5):
                        dof = wheel_dofs[w] if m == 4 else dofs[w, m]
                        if dof < 0:
                            g_loc[m] = 0.0
                            continue
                        g = -colw[k, dof]
                        for j in range(4):
                            g += shape[k, j] * cols[k, j, dof]
                        g_loc[m] = g
                    s = -g_loc[4]
                    for j in range(4):
                        s += shape[w, j] * g_loc[j]
                    s_mat[w, k] = s
            for w in range(4):
                for k in range(4):
                    s_sym[w, k] = 0.5 * (s_mat[w, k] + s_mat[k, w])
                s_sym[w, w] += bubble[w]  # the rail under the wheel, in series with Hertz
            _spd_inverse(s_sym, s_inv, work)
        else:
            for w in range(4):
                s = delta0[w] + eta[w, col]
                for k in range(b_ptr[w], b_ptr[w + 1]):
                    s += b_val[k] * ylin[b_idx[k]]
                d[w] = s
        iterations = solve_contact(
            d,
            s_inv,
            delta_ref,
            p_ref,
            k_h,
            hertz_g,
            law_linear,
            delta,
            force,
            stiffness,
            contact_tol,
            work,
        )
        if iterations < 0:
            return 2, step + 1, -1
        # the new displacements y = ylin - G P (in place in ylin), then Newmark's update in a
        # loop of its own: alone it vectorises (the same operations, in the same order)
        if travel:
            for i in range(n):
                g_sum = 0.0
                for k in range(4):
                    g = -colw[k, i]
                    for j in range(4):
                        g += shape[k, j] * cols[k, j, i]
                    g_sum += g * force[k]
                ylin[i] = ylin[i] + u0[i] - g_sum
        else:
            f0, f1, f2, f3 = force[0], force[1], force[2], force[3]
            for i in range(n):
                ylin[i] -= gmat[i, 0] * f0 + gmat[i, 1] * f1 + gmat[i, 2] * f2 + gmat[i, 3] * f3
        for i in range(n):
            _newmark_update(i, ylin[i], coef, dt, gamma, y, v, a, tmp, tmp2)
        worst = _diverged(y, max_disp)
        if worst >= 0:
            return 1, step + 1, worst
        _antialias_step(loop, carry, y, v, a, raw)
        _extras(p_ref, force, eta[:, col], f_act, cmd, bump, extra)
        _track_loss(extra[:4], t_next, in_loss, loss_start, intervals, n_intervals, loss_time, dt)
        record = (step + 1) % record_every == 0
        column = (step + 1) // record_every
        _record(out_rows, yva, n, y, v, a, extra, rows, column, peaks, sumsq, record, rail)
        if travel:  # contact<w>.rail_z: the rail under the moving wheel (zero rows in ``out``)
            for w in range(4):
                r = -rail0[w] - bubble[w] * force[w]
                for j in range(4):
                    dof = dofs[w, j]
                    if dof >= 0:
                        r += shape[w, j] * (q0[dof] + y[dof])
                peaks[rz[w]] = max(peaks[rz[w]], abs(r))
                sumsq[rz[w]] += r * r
                if record:
                    rows[rz[w], column] = r
    return 0, k1, -1


@numba.njit(**_JIT)
def run_zhai(dt, k0, k1, matrices, contact, eta, meas_noise, loop, state):
    """Zhai's explicit two-step method (Int. J. Numer. Meth. Eng. 39, 1996), psi = phi = 1/2.

    ``X+ = X + V dt + (1/2 + psi) A dt^2 - psi A- dt^2``,
    ``V+ = V + (1 + phi) A dt - phi A- dt``, then ``A+ = M^-1 F(X+, V+)``; on the first step
    ``psi = phi = 0``. At a sample of an ideal force ``A`` and ``A-`` both jump by
    ``M^-1 F_a df`` (:func:`_force_step`).

    ``matrices = (k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, m_band, m_inv_fa)``: ``K`` and
    ``C`` as CSR triplets, the band Cholesky factor of ``M`` and ``M^-1 F_a``; ``contact``,
    ``loop`` and ``state``: see the module notes. Zhai's own ``carry[3]`` holds the previous
    step's acceleration.
    """
    k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, m_band, m_inv_fa = matrices
    bmat, delta0, p0, k_h, hertz_g, linear, compliance, rail_rows = contact
    rail = (rail_rows, compliance, p0)
    f_a, _, meas_rows, _, servo, bumps, out_rows, record_every = loop[:8]
    max_disp, control_every = loop[8:10]
    act_phi, act_gam, act_c, act_d = servo
    bump_limit, bump_k = bumps
    n_meas = meas_rows[0].size - 1
    n_out = out_rows[0].size - 1 + N_EXTRA
    y, v, a, carry, loss, rows, peaks, sumsq = state
    _, cmd, f_act, a_prev, xa, _, applied, _, _ = carry
    in_loss, loss_start, intervals, n_intervals, loss_time = loss
    n = y.size
    ideal_force = act_phi.shape[0] == 0 and n_meas > 0  # steps of force at the samples
    yva = np.zeros(n_out)
    extra = np.zeros(N_EXTRA)
    bump = np.zeros(2)
    f_total = np.zeros(2)
    m_fwd, m_back, m_inv = band_rows(m_band)
    m_w = m_fwd.shape[1]
    m_pad = np.zeros(n + 2 * m_w)
    kx = np.zeros(n)
    cv = np.zeros(n)
    rhs = np.zeros(n)
    meas = np.zeros(n_meas)
    raw = np.zeros(n_meas)
    force = np.zeros(4)
    stiffness = np.zeros(4)
    delta = np.zeros(4)
    da = np.zeros(n if ideal_force else 0)

    if k0 == 0:
        _begin(eta[:, 0], contact, np.zeros(4), loop, state)
    for step in range(k0, k1):
        t_next = (step + 1) * dt
        col = step + 1 - k0  # column of step + 1 in this chunk's wheel inputs
        if n_meas > 0 and step % control_every == 0:
            _sample(loop, carry, y, v, a, meas_noise, step - k0, meas)
            if ideal_force and _force_step(m_inv_fa, act_d, applied, f_act, da):
                for i in range(n):  # A and A- alike: the trend A - A- stays the smooth part's
                    a[i] += da[i]
                    a_prev[i] += da[i]
        psi = 0.0 if step == 0 else 0.5
        for i in range(n):
            y[i] += v[i] * dt + (0.5 + psi) * a[i] * dt * dt - psi * a_prev[i] * dt * dt
            v[i] += (1.0 + psi) * a[i] * dt - psi * a_prev[i] * dt
            a_prev[i] = a[i]
        worst = _diverged(y, max_disp)
        if worst >= 0:
            return 1, step + 1, worst
        trial = delta0 + bmat @ y + eta[:, col]
        series_law(trial, delta0, p0, k_h, hertz_g, linear, compliance, delta, force, stiffness)
        # servo force at the end of the step, bump stops on the new strokes
        _actuator_step(act_phi, act_gam, act_c, act_d, xa, applied, f_act)
        _bump_stop(f_a, y, bump_limit, bump_k, f_act, bump, f_total)
        csr_matvec(k_ptr, k_idx, k_val, y, kx)
        csr_matvec(c_ptr, c_idx, c_val, v, cv)
        for i in range(n):
            rhs[i] = (
                f_a[i, 0] * f_total[0]
                + f_a[i, 1] * f_total[1]
                - kx[i]
                - cv[i]
                - (
                    bmat[0, i] * force[0]
                    + bmat[1, i] * force[1]
                    + bmat[2, i] * force[2]
                    + bmat[3, i] * force[3]
                )
            )
        band_solve(m_fwd, m_back, m_inv, rhs, m_pad)
        for i in range(n):
            a[i] = m_pad[m_w + i]
        _antialias_step(loop, carry, y, v, a, raw)
        _extras(p0, force, eta[:, col], f_act, cmd, bump, extra)
        _track_loss(extra[:4], t_next, in_loss, loss_start, intervals, n_intervals, loss_time, dt)
        record = (step + 1) % record_every == 0
        column = (step + 1) // record_every
        _record(out_rows, yva, n, y, v, a, extra, rows, column, peaks, sumsq, record, rail)
    return 0, k1, -1

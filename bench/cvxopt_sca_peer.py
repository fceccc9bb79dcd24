#!/usr/bin/python3
"""The letter's route for the slot problem, as a timing stand-in for CVX.

bisac's peer comparison (bench/peer_comparison.cc). Run with Debian's /usr/bin/python3 (it has
python3-cvxopt); bench/run_peers.sh finds the interpreter by testing
`import cvxopt, matplotlib`.

What it does (the letter's Algorithm 1, inner loop; SPEC sections 4-5):

  SCA from q^0 = the previous positions p_m. At iterate q^k, one conic program
  (the letter's Problem 2, eq. 36) in the scaled variables x = (q_free - p)/L,
  L = Vmax dT, and the S-procedure multiplier mu:

    minimize    g^T x,  g = grad CRB(q^k) L / CRB(q^k)      (eq. 28: the
                first-order expansion alone, the letter's surrogate, a
                linear objective; the 1/CRB(q^k) scaling only changes units)
    subject to  |x_m| <= 1 for each movable UAV             (eq. 23c: SOC)
                2 D^T (q1 - q2) - |D|^2 >= d_min^2, D = q1^k - q2^k
                                                           (eq. 35: linear)
                the S-procedure LMI of SPEC section 4       (eq. 34, E4)
                  [ mu I + F        F h(q1)                      ]
                  [ h(q1)^H F   h(q1)^H F h(q1) - t - mu eps^2  ]  >= 0,
                  mu >= 0,  t = gamma_c sigma_c^2 / Pt,
                when gamma_c is on.

  The LMI's channel h_hat = h(u_hat, q1) depends on q1 nonlinearly (amplitude
  sqrt(beta_d(d1) d1^-alpha) and steering phases). The letter treats h_hat as
  given at each SCA step; taken literally, the LMI would then not involve q1
  at all. The choice made here, so that the LMI constrains q1, stays affine
  in its variables, and every iterate meets the TRUE robust constraint (a
  convex inner approximation, as SCA requires of its constraints):
    * F = f f^H with f = h(q1^k)/|h(q1^k)|, the MRT beamformer at the
      iterate (the letter's "given" channel), a dense complex Nt-vector;
    * h(q1) = alpha f: the direction is frozen at the iterate and the
      amplitude becomes a new variable alpha. Freezing the direction loses
      nothing: with F re-designed from the same channel, a unitary
      congruence shows the LMI depends on h only through |h|;
    * alpha <= A(s^k) + A'(s^k) (s - s^k), s = d1^2 = |q1 - u_hat|^2 + H1^2,
      A(s) = |h| as a function of s: the tangent of A in s, a global lower
      bound of |h(q1)| where A is convex in s (checked on a grid at start-up
      and reported as amplitude_convex_in_d2; true for the default scenario).
      Since A' < 0 this reads |q1 - u_hat|^2 <= r_k^2 + (A^k - alpha)/|A'|,
      a second-order cone in (q1, alpha);
    * the corner h^H F h = alpha^2 is replaced by its tangent
      2 a^k alpha - (a^k)^2 <= alpha^2, a^k = |h(q1^k)|, so the LMI is affine
      in (alpha, mu). By the Schur complement it implies (alpha - eps)^2 >= t,
      hence |h(q1)| >= alpha >= eps + sqrt(t): the closed form of SPEC 4.
      At convergence alpha -> a^k and both tangents are exact;
    * the bottom row/column is scaled by 1/s, s = max(a^k, eps, sqrt t) (a
      congruence; preserves definiteness) so that entries are O(1).
  The (Nt+1) complex Hermitian LMI is passed as the equivalent real
  symmetric 2(Nt+1) LMI [[A, -B], [B, A]] (H = A + jB). cvxopt.solvers.sdp
  accepts only linear and 's' cones, so the program is given to
  cvxopt.solvers.conelp (the cone solver sdp() itself calls) with dims
  {'l': separation and mu >= 0, 'q': one 3-cone per mobility disc and the
  4-cone of the amplitude bound, 's': [2(Nt+1)]}. cvxopt's default tolerances (abstol 1e-7, reltol 1e-6,
  feastol 1e-7), no tuning. OpenBLAS/OMP threads are set to 1 (the C++
  solvers are single-threaded).

  Stop when |CRB^{k+1} - CRB^k| <= eta CRB^k (eta = sca_rel_tolerance) or
  k = k_max (sca_max_iterations). Returned: the iterate with the lowest CRB
  among those meeting the ORIGINAL constraints (mobility, separation, the
  robust SNR closed form; relative tolerance 1e-9), as bisac's own `letter`
  surrogate does; if none does, the last iterate. A subproblem that cvxopt
  does not solve to status 'optimal' ends the run (reported as a failure;
  the best/last iterate so far is returned).

  Timing: wall time (time.perf_counter) of the whole SCA loop for the slot,
  model evaluations and matrix assembly included (CVX would add its own
  modeling layer on top), and separately the time inside conelp per
  subproblem.

Modes:
  cvxopt_sca_peer.py PROBLEMS.json --serve    one request per stdin line,
      "solve INDEX" -> one JSON line on stdout; "quit" ends (used by
      bench/peer_comparison, which interleaves the solvers per problem).
  cvxopt_sca_peer.py PROBLEMS.json [--limit N]  solve all, print JSON lines.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from cvxopt import matrix, solvers  # noqa: E402

solvers.options["show_progress"] = False

FEAS_REL_TOL = 1e-9


class Model:
    """The scenario's CRB and channel amplitude (SPEC section 2)."""

    def __init__(self, sc):
        self.h1 = sc["altitude1_m"]
        self.h2 = sc["altitude2_m"]
        self.kappa = sc["kappa_per_m2"]
        self.nt = int(sc["num_tx_antennas"])
        self.pt = sc["tx_power_w"]
        self.noise = sc["comm_noise_w"]
        self.beta0 = sc["beta0"]
        self.alpha = sc["path_loss_exponent"]
        self.nlos = sc["nlos_factor"]
        self.e1 = sc["los_e1"]
        self.e2 = sc["los_e2"]
        self.elevation = sc["los_angle"] == "elevation"
        self.kmax = int(sc["sca_max_iterations"])
        self.eta = sc["sca_rel_tolerance"]

    def crb(self, u, q1, q2, grad=False):
        """CRB(u; q1, q2) [m^2] and its gradients (port of core/crb.cc)."""
        r1 = u - q1
        r2 = u - q2
        rho1 = r1 @ r1
        rho2 = r2 @ r2
        d1 = rho1 + self.h1 * self.h1
        d2 = rho2 + self.h2 * self.h2
        w1 = self.kappa / d1 ** 3
        w2 = self.kappa / d2 ** 3
        cross = r1[0] * r2[1] - r1[1] * r2[0]
        s = w1 * rho1 + w2 * rho2
        det = w1 * w2 * cross * cross
        if not (det > 0.0) or not math.isfinite(det):
            return (math.inf, None, None) if grad else math.inf
        crb = s / det
        if not grad:
            return crb
        dw1 = (6.0 * w1 / d1) * r1
        dw2 = (6.0 * w2 / d2) * r2
        ds1 = dw1 * rho1 - 2.0 * w1 * r1
        ddet1 = det * (dw1 / w1 + (2.0 / cross) * np.array([-r2[1], r2[0]]))
        ds2 = dw2 * rho2 - 2.0 * w2 * r2
        ddet2 = det * (dw2 / w2 + (2.0 / cross) * np.array([r1[1], -r1[0]]))
        return crb, (ds1 - crb * ddet1) / det, (ds2 - crb * ddet2) / det

    def gain(self, d):
        """|h|^2 = beta_d(d) d^-alpha and its derivative in d."""
        ratio = min(1.0, self.h1 / d)
        ang = math.asin(ratio) if self.elevation else math.acos(ratio)
        theta = ang * 180.0 / math.pi
        p = 1.0 / (1.0 + self.e1 * math.exp(-self.e2 * (theta - self.e1)))
        beta = self.beta0 * (p + (1.0 - p) * self.nlos)
        g = beta * d ** (-self.alpha)
        # d theta / d d (degrees): asin(H/d)' = -H / (d^2 sqrt(1 - H^2/d^2)).
        root = math.sqrt(max(1.0 - ratio * ratio, 1e-300))
        dang = -self.h1 / (d * d * root)
        if not self.elevation:
            dang = -dang
        dtheta = dang * 180.0 / math.pi
        dp = self.e2 * p * (1.0 - p) * dtheta
        dbeta = self.beta0 * (1.0 - self.nlos) * dp
        dg = dbeta * d ** (-self.alpha) - self.alpha * g / d
        return g, dg

    def amplitude(self, u, q1):
        """a(q1) = |h(u, q1)| and its gradient in q1; the unit beamformer f."""
        e = q1 - u
        d = math.sqrt(e @ e + self.h1 * self.h1)
        g, dg = self.gain(d)
        a = math.sqrt(g)
        grad = (dg / (2.0 * a)) * e / d
        self.last_da_ds = dg / (2.0 * a) / (2.0 * d)  # dA/ds, s = d^2
        cos_t = self.h1 / d
        k = np.arange(self.nt)
        f = np.exp(1j * math.pi * k * cos_t) / math.sqrt(self.nt)
        return a, grad, f


class Slot:
    """One slot problem in the scaled variables x = (q_free - p)/L: which UAVs
    move, where x sits in the program's variables, and the test of the
    ORIGINAL constraints."""

    def __init__(self, model, p):
        self.m = model
        self.u = np.array(p["u_hat"], dtype=float)
        self.prev = [np.array(p["p1"], dtype=float), np.array(p["p2"], dtype=float)]
        self.L = p["max_step_m"]
        self.dmin = p["min_separation_m"]
        self.eps = p["eps"]
        self.free = [bool(p["move_uav1"]) and self.L > 0, bool(p["move_uav2"]) and self.L > 0]
        self.block = []
        n = 0
        for m in range(2):
            self.block.append(n if self.free[m] else -1)
            n += 2 if self.free[m] else 0
        self.nv = n
        self.snr_on = p["gamma_c_db"] is not None
        if self.snr_on:
            self.t = p["required_worst_gain"]
            self.a_req = self.eps + math.sqrt(self.t)
        self.lmi = self.snr_on and self.free[0]

    def pair(self, x):
        q = [self.prev[0].copy(), self.prev[1].copy()]
        for m in range(2):
            if self.block[m] >= 0:
                b = self.block[m]
                q[m] = self.prev[m] + self.L * x[b:b + 2]
        return q

    def feasible(self, q):
        for m in range(2):
            step = np.linalg.norm(q[m] - self.prev[m])
            if self.free[m]:
                if step > self.L * (1 + FEAS_REL_TOL):
                    return False
            elif step > FEAS_REL_TOL * max(1.0, np.linalg.norm(self.prev[m])):
                return False
        if np.linalg.norm(q[0] - q[1]) < self.dmin * (1 - FEAS_REL_TOL):
            return False
        if self.snr_on:
            a, _, _ = self.m.amplitude(self.u, q[0])
            if a < self.a_req * (1 - FEAS_REL_TOL):
                return False
        return True

    def lmi_scale(self, ak):
        return max(ak, self.eps, math.sqrt(self.t))


# The conic program at iterate q (the letter's Problem 2, eq. 36), built in
# its cones' order: 'l' (separation_row, then mu >= 0), 'q' (mobility_cones,
# then amplitude_cone), 's' (lmi_block). Variables z = (x, alpha/s, mu), nz
# of them.

def separation_row(slot, q, nz):
    """Eq. 35, linearized at q, normalized by d_min^2: one 'l' row and rhs."""
    D = q[0] - q[1]
    base = [slot.prev[0] if slot.free[0] else q[0], slot.prev[1] if slot.free[1] else q[1]]
    row = np.zeros(nz)
    k = 1.0 / (slot.dmin * slot.dmin)
    if slot.free[0]:
        row[slot.block[0]:slot.block[0] + 2] = -2.0 * slot.L * D * k
    if slot.free[1]:
        row[slot.block[1]:slot.block[1] + 2] = 2.0 * slot.L * D * k
    rhs = -(slot.dmin ** 2 + D @ D - 2.0 * D @ (base[0] - base[1])) * k
    return row, rhs


def mobility_cones(slot, nz):
    """Eq. 23c: [1; x_m] in Q^3 per movable UAV. Rows, rhs, cone sizes."""
    g_rows, h_rows, q_dims = [], [], []
    for m in range(2):
        if slot.block[m] < 0:
            continue
        b = slot.block[m]
        rows = np.zeros((3, nz))
        rows[1, b] = -1.0
        rows[2, b + 1] = -1.0
        g_rows.extend(rows)
        h_rows.extend([1.0, 0.0, 0.0])
        q_dims.append(3)
    return g_rows, h_rows, q_dims


def amplitude_cone(slot, q, nz):
    """|q1 - u|^2 <= r_k^2 + (A^k - alpha)/|A'| as a 4-cone (scaled by L^2):
    ||(2 v, w - 1)|| <= w + 1, v = (q1 - u)/L, w = (r_k^2 + (A^k - alpha)/|A'|)/L^2."""
    ak, _, _ = slot.m.amplitude(slot.u, q[0])
    dads = slot.m.last_da_ds
    if not dads < 0.0:
        raise ValueError("amplitude not decreasing in d^2 at the iterate")
    sc = slot.lmi_scale(ak)
    b = slot.block[0]
    L2 = slot.L * slot.L
    rk2 = float((q[0] - slot.u) @ (q[0] - slot.u))
    w0 = (rk2 + ak / abs(dads)) / L2
    kal = sc / (abs(dads) * L2)          # w = w0 - kal * (alpha / sc)
    c = (slot.prev[0] - slot.u) / slot.L  # v = x1 + c
    rows = np.zeros((4, nz))
    rows[0, slot.nv] = kal                # s0 = w + 1
    rows[1, b] = -2.0                     # s1,2 = 2 (x1 + c)
    rows[2, b + 1] = -2.0
    rows[3, slot.nv] = kal                # s3 = w - 1
    return list(rows), [w0 + 1.0, 2.0 * c[0], 2.0 * c[1], w0 - 1.0]


def lmi_block(slot, q, nz):
    """The S-procedure LMI in (alpha~ = alpha/s, mu), real 2(Nt+1) form."""
    nt = slot.m.nt
    ak, _, f = slot.m.amplitude(slot.u, q[0])
    t, eps = slot.t, slot.eps
    sc = slot.lmi_scale(ak)
    F = np.outer(f, f.conj())

    def herm(top_left, col, corner):
        M = np.zeros((nt + 1, nt + 1), dtype=complex)
        M[:nt, :nt] = top_left
        M[:nt, nt] = col
        M[nt, :nt] = col.conj()
        M[nt, nt] = corner
        return M

    def real(M):
        A, B = M.real, M.imag
        return np.block([[A, -B], [B, A]])

    zero = np.zeros((nt, nt))
    # Corner (2 a^k alpha - a_k^2 - t - mu eps^2) / sc^2, alpha = sc alpha~.
    M0 = herm(F, np.zeros(nt), -(ak * ak + t) / (sc * sc))
    mats = [np.zeros((nt + 1, nt + 1), dtype=complex) for _ in range(nz)]
    mats[slot.nv] = herm(zero, f, 2.0 * ak / sc)
    mats[slot.nv + 1] = herm(np.eye(nt), np.zeros(nt), -eps * eps / (sc * sc))
    # s = h - G z: h = vec(M0), column i of G = -vec(M_i) (column-major).
    hs = real(M0).reshape(-1, order="F")
    Gs = np.column_stack([-real(Mi).reshape(-1, order="F") for Mi in mats])
    return Gs, hs


def subproblem(slot, q, g):
    """The conic program at iterate q with objective g^T x: c, G, h, dims."""
    nz = slot.nv + (2 if slot.lmi else 0)  # x, then alpha/s and mu
    c = np.zeros(nz)
    c[: slot.nv] = g
    g_rows, h_rows = [], []
    n_l = 0
    if slot.dmin > 0:
        row, rhs = separation_row(slot, q, nz)
        g_rows.append(row)
        h_rows.append(rhs)
        n_l += 1
    if slot.lmi:  # mu >= 0
        row = np.zeros(nz)
        row[slot.nv + 1] = -1.0
        g_rows.append(row)
        h_rows.append(0.0)
        n_l += 1
    rows, hq, q_dims = mobility_cones(slot, nz)
    g_rows.extend(rows)
    h_rows.extend(hq)
    if slot.lmi:
        rows, hq = amplitude_cone(slot, q, nz)
        g_rows.extend(rows)
        h_rows.extend(hq)
        q_dims.append(4)
    G = np.array(g_rows, dtype=float).reshape(-1, nz)
    h = np.array(h_rows, dtype=float)
    s_dims = []
    if slot.lmi:
        Gs, hs = lmi_block(slot, q, nz)
        G = np.vstack([G, Gs])
        h = np.concatenate([h, hs])
        s_dims.append(2 * (slot.m.nt + 1))
    dims = {"l": n_l, "q": q_dims, "s": s_dims}
    return c, G, h, dims


# The SCA loop (Algorithm 1's inner loop): solve_slot, one conelp per
# iteration (sca_step), the result as one JSON-ready record (result_record).

def scaled_gradient(slot, j1, j2, crb):
    """g = grad CRB(q^k) L / CRB(q^k) over the free coordinates (eq. 28)."""
    g = np.zeros(slot.nv)
    for mm, jm in ((0, j1), (1, j2)):
        if slot.block[mm] >= 0:
            g[slot.block[mm]:slot.block[mm] + 2] = jm * slot.L / crb
    return g


def sca_step(slot, q, g, sub_us):
    """One conic program at q; its time [us] appended to sub_us. The new
    scaled x, or the failure status when conelp is not 'optimal'."""
    c, G, h, dims = subproblem(slot, q, g)
    ts = time.perf_counter()
    sol = solvers.conelp(matrix(c), matrix(G), matrix(h), dims)
    sub_us.append((time.perf_counter() - ts) * 1e6)
    if sol["status"] != "optimal":
        return None, "conelp: " + sol["status"]
    z = np.array(sol["x"]).ravel()
    return z[: slot.nv], None


def result_record(result, wall_us, iters, sub_us, status, returned_feasible):
    return {
        "q1": [float(result[0][0]), float(result[0][1])],
        "q2": [float(result[1][0]), float(result[1][1])],
        "time_us": wall_us,
        "iterations": iters,
        "subproblems": len(sub_us),
        "conelp_us_median": float(np.median(sub_us)) if sub_us else 0.0,
        "conelp_us_total": float(np.sum(sub_us)) if sub_us else 0.0,
        "status": status,
        "returned_feasible": returned_feasible,
    }


def solve_slot(slot):
    """SCA from the previous positions until |CRB^{k+1} - CRB^k| <= eta CRB^k
    or k_max; the feasible iterate with the lowest CRB (else the last)."""
    m = slot.m
    t0 = time.perf_counter()
    x = np.zeros(slot.nv)
    q = slot.pair(x)
    crb, j1, j2 = m.crb(slot.u, q[0], q[1], grad=True)
    best = (crb, q) if (math.isfinite(crb) and slot.feasible(q)) else None
    iters, sub_us, status = 0, [], "ok"
    for _ in range(m.kmax):
        if not math.isfinite(crb):
            status = "singular CRB at iterate"
            break
        x_new, failure = sca_step(slot, q, scaled_gradient(slot, j1, j2, crb), sub_us)
        if failure is not None:
            status = failure
            break
        q_new = slot.pair(x_new)
        crb_new, j1, j2 = m.crb(slot.u, q_new[0], q_new[1], grad=True)
        iters += 1
        if math.isfinite(crb_new) and slot.feasible(q_new) and (best is None or crb_new < best[0]):
            best = (crb_new, q_new)
        done = abs(crb_new - crb) <= m.eta * abs(crb)
        x, q, crb = x_new, q_new, crb_new
        if done:
            break
    result = best[1] if best is not None else q
    wall_us = (time.perf_counter() - t0) * 1e6
    return result_record(result, wall_us, iters, sub_us, status, best is not None)


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1]) as fh:
        data = json.load(fh)
    model = Model(data["scenario"])
    problems = data["problems"]
    # Self-check of the channel model against the C++ robust-SNR disc.
    worst = 0.0
    for p in problems:
        disc = p.get("snr_disc")
        if disc and disc["reachable"] and disc["r_max_m"] != "inf":
            a, _, _ = model.amplitude(np.zeros(2), np.array([disc["r_max_m"], 0.0]))
            req = p["eps"] + math.sqrt(p["required_worst_gain"])
            worst = max(worst, abs(a / req - 1.0))
    # Convexity of A(s) = |h| in s = d^2 (the amplitude bound's tangent is a
    # global lower bound where it holds): second differences on a grid.
    h1 = model.h1
    grid = np.linspace(h1 * h1, (100.0 * h1) ** 2, 20001)
    amp = np.array([math.sqrt(model.gain(math.sqrt(v))[0]) for v in grid])
    convex = bool(np.all(amp[2:] - 2.0 * amp[1:-1] + amp[:-2] >= -1e-12 * amp[1:-1]))
    if not convex:
        print("cvxopt_sca_peer: warning: |h| is not convex in d^2 on [H1, 100 H1]; "
              "the amplitude bound may not be conservative", file=sys.stderr)
    if worst > 1e-9:
        print(f"cvxopt_sca_peer: channel model disagrees with the C++ disc by {worst:.3e}",
              file=sys.stderr)
        return 1

    def run(i):
        out = solve_slot(Slot(model, problems[i]))
        out["index"] = i
        return out

    if "--serve" in argv:
        print(json.dumps({"ready": True, "problems": len(problems),
                          "disc_check_rel": worst,
                          "amplitude_convex_in_d2": convex}), flush=True)
        for line in sys.stdin:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "quit":
                break
            if parts[0] == "solve":
                try:
                    out = run(int(parts[1]))
                except Exception as exc:  # report, keep serving
                    out = {"index": int(parts[1]), "status": f"exception: {exc}",
                           "q1": problems[int(parts[1])]["p1"],
                           "q2": problems[int(parts[1])]["p2"], "time_us": 0.0,
                           "iterations": 0, "subproblems": 0,
                           "conelp_us_median": 0.0, "conelp_us_total": 0.0,
                           "returned_feasible": False}
                print(json.dumps(out), flush=True)
        return 0
    limit = len(problems)
    if "--limit" in argv:
        limit = int(argv[argv.index("--limit") + 1])
    for i in range(min(limit, len(problems))):
        print(json.dumps(run(i)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

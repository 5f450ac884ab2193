#!/usr/bin/env python3
"""A numeric reading of eom's attribute text, independent of sympy.physics.mechanics.

The comparison scripts (sympy_bodies.py, sympy_constraints.py) build each system twice: once
with sympy.physics.mechanics (frames, points, bodies, Kane or Lagrange), once as the attribute
text eom will read. This module evaluates the text itself, with mpmath at high precision and
central finite differences, so that the SymPy model and the text are checked against each other
before either is compared with eom:

  T(q, dq) = kinetic + sum particles m/2 |dot(p)|^2 + sum bodies (m/2 |dot(c)|^2 + 1/2 W' I W),
             W the body-frame angular velocity, skew(W) = R' dot(R) (planar: W = dot(angle)),
  V(q)     = potential - sum m g.c (particles and bodies) + springs,
  D(q, dq) = dissipation + dampers,
  Q_i      = force(F, along = x): F dx/dq_i; force(F, at = p): F . dp/dq_i;
             torque(tau, on = R, axis = a): tau a . dW/d(dq_i); generalized_force(q = e),
  M = d2T/ddq2 (exact polarization of the quadratic T), f = Q - dV/dq - dD/ddq + dT/dq
      - (d2T/ddq dq) dq, constraints phi(q), Phi_q by differences.

Supported language: the subset the comparison systems use (scalars, 2- and 3-vectors, planar
and spatial rotations, the functions and methods of eom's expression language; the keys
`define`, `body`, `particle`, `gravity`, `torque`, `force`, `generalized_force`, `potential`,
`kinetic`, `dissipation`, `constraints`, `independent`, `equilibrium`, `inputs`). Time `t`,
prescribed motion, springs and dampers between points are not supported.

Precision: mp.dps = 60, difference step 1e-12 (central differences: truncation ~1e-24 relative,
rounding ~1e-36 for second differences), so every number this module returns is good to far
better than the 1e-10 the comparisons ask for.
"""

import ast
import re

import mpmath as mp

DPS = 60
H = mp.mpf("1e-12")


def _split_top(text):
    """Splits `a, b(c, d), e = [f, g]` at the commas of depth 0."""
    items, depth, cur = [], 0, []
    for ch in text:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            items.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
    if "".join(cur).strip():
        items.append("".join(cur).strip())
    return items


class Vec(tuple):
    pass


class Rot:
    def __init__(self, rows):
        self.rows = rows  # list of lists (2x2 or 3x3)

    @property
    def dim(self):
        return len(self.rows)


def _rot_axis(axis, a):
    c, s = mp.cos(a), mp.sin(a)
    if axis == "x":
        return Rot([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return Rot([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    if axis == "z":
        return Rot([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return Rot([[c, -s], [s, c]])


def _matmul(a, b):
    n = len(a)
    return [[mp.fsum(a[i][k] * b[k][j] for k in range(n)) for j in range(n)] for i in range(n)]


def _mul(x, y):
    if isinstance(x, Rot) and isinstance(y, Rot):
        return Rot(_matmul(x.rows, y.rows))
    if isinstance(x, Rot) and isinstance(y, Vec):
        return Vec(mp.fsum(r[k] * y[k] for k in range(len(y))) for r in x.rows)
    if isinstance(x, Vec):
        return Vec(v * y for v in x)
    if isinstance(y, Vec):
        return Vec(x * v for v in y)
    return x * y


def _add(x, y, sign=1):
    if isinstance(x, Vec):
        return Vec(a + sign * b for a, b in zip(x, y))
    if isinstance(x, Rot):
        return Rot([[a + sign * b for a, b in zip(ra, rb)] for ra, rb in zip(x.rows, y.rows)])
    return x + sign * y


def _sub_struct(x, y):
    return _add(x, y, -1)


def _scale(x, s):
    if isinstance(x, Vec):
        return Vec(v * s for v in x)
    if isinstance(x, Rot):
        return Rot([[v * s for v in r] for r in x.rows])
    return x * s


_FUNCS = {
    "sin": mp.sin, "cos": mp.cos, "tan": mp.tan, "asin": mp.asin, "acos": mp.acos,
    "atan": mp.atan, "sinh": mp.sinh, "cosh": mp.cosh, "tanh": mp.tanh, "exp": mp.exp,
    "ln": mp.log, "sqrt": mp.sqrt,
}


class Model:
    """The attribute text, parsed once; evaluate with `at(q, dq, u)`-style methods."""

    def __init__(self, text, params):
        mp.mp.dps = DPS
        self.text = text
        self.params = {k: mp.mpf(str(v)) for k, v in params.items()}
        self.coordinates, self.inputs = [], []
        self.defines = []  # (name, ast)
        self.kinetic = []
        self.potential = []
        self.dissipation = []
        self.bodies = []  # dict(mass, at, rotation|angle, inertia)
        self.particles = []  # (mass, at)
        self.gravity = None
        self.torques = []  # (tau, on, axis)
        self.forces = []  # ('along', F, x) or ('at', F, p)
        self.gen_forces = []  # (coordinate, expr)
        self.constraints = []
        self.independent = None
        self.equilibrium = {}
        self.equilibrium_solve = False
        for item in _split_top(text):
            m = re.match(r"^(\w+)\s*=\s*(.*)$", item, re.S)
            if m and not re.match(r"^\w+\s*\(", item):
                key, expr = m.group(1), self._parse(m.group(2))
                if key == "gravity":
                    self.gravity = expr
                elif key in ("kinetic", "potential", "dissipation"):
                    getattr(self, key).append(expr)
                else:
                    raise ValueError(f"unsupported key {key}")
                continue
            call = self._parse(item)
            key = call.func.id
            kw = {k.arg: k.value for k in call.keywords}
            if key == "coordinates":
                self.coordinates = [a.id for a in call.args]
            elif key == "inputs":
                self.inputs = [a.id for a in call.args]
            elif key == "define":
                self.defines = [(k.arg, k.value) for k in call.keywords]
            elif key == "body":
                self.bodies.append(kw)
            elif key == "particle":
                self.particles.append((kw["mass"], kw["at"]))
            elif key == "torque":
                self.torques.append((call.args[0], kw["on"], kw.get("axis")))
            elif key == "force":
                if "along" in kw:
                    self.forces.append(("along", call.args[0], kw["along"]))
                else:
                    self.forces.append(("at", call.args[0], kw["at"]))
            elif key == "generalized_force":
                self.gen_forces += [(k.arg, k.value) for k in call.keywords]
            elif key == "constraints":
                self.constraints = list(call.args)
            elif key == "independent":
                self.independent = [a.id for a in call.args]
            elif key == "equilibrium":
                if call.args and isinstance(call.args[0], ast.Call) and call.args[0].func.id == "solve":
                    self.equilibrium_solve = True
                    self.equilibrium = {k.arg: k.value for k in call.args[0].keywords}
                else:
                    self.equilibrium = kw
            else:
                raise ValueError(f"unsupported key {key}")
        self.n = len(self.coordinates)
        self._env_cache = {}

    @staticmethod
    def _parse(src):
        return ast.parse(src.strip(), mode="eval").body

    # ---- evaluation -------------------------------------------------------------------------

    def _env(self, q, u):
        key = (tuple(q), tuple(u))
        env = self._env_cache.get(key)
        if env is None:
            if len(self._env_cache) > 20000:
                self._env_cache.clear()
            env = dict(self.params)
            env.update(zip(self.coordinates, q))
            env.update(zip(self.inputs, u))
            env["PI"] = mp.pi
            for name, node in self.defines:
                env[name] = self._ev(node, env, q, None, u)
            self._env_cache[key] = env
        return env

    def value(self, node, q, dq=None, u=()):
        u = tuple(u) or tuple(mp.mpf(0) for _ in self.inputs)
        return self._ev(node, self._env(q, u), q, dq, u)

    def _ev(self, node, env, q, dq, u):
        ev = lambda x: self._ev(x, env, q, dq, u)  # noqa: E731
        if isinstance(node, ast.Constant):
            return mp.mpf(str(node.value))
        if isinstance(node, ast.Name):
            return env[node.id]
        if isinstance(node, ast.List):
            elts = [ev(e) for e in node.elts]
            if elts and isinstance(elts[0], Vec):
                return Rot([list(e) for e in elts])  # a 3x3 literal (inertia)
            return Vec(elts)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return _scale(ev(node.operand), -1)
        if isinstance(node, ast.BinOp):
            a, b = ev(node.left), ev(node.right)
            if isinstance(node.op, ast.Add):
                return _add(a, b)
            if isinstance(node.op, ast.Sub):
                return _sub_struct(a, b)
            if isinstance(node.op, ast.Mult):
                return _mul(a, b)
            if isinstance(node.op, ast.Div):
                return _scale(a, 1 / b)
        if isinstance(node, ast.Call):
            if isinstance(node.func, ast.Attribute):  # method call x.f(args)
                recv = ev(node.func.value)
                name = node.func.attr
                args = [ev(a) for a in node.args]
                if name == "powi" or name == "powf":
                    return recv ** args[0]
                if name in ("x", "y", "z"):
                    return recv["xyz".index(name)]
                if name == "transpose":
                    return Rot([list(r) for r in zip(*recv.rows)])
                return _FUNCS[name](recv)
            name = node.func.id
            if name == "dot":
                return self._dot(node.args[0], q, dq, u)
            args = [ev(a) for a in node.args]
            if name in ("rot_x", "rot_y", "rot_z"):
                return _rot_axis(name[-1], args[0])
            if name == "rot":
                return _rot_axis("p", args[0])
            if name == "inner":
                return mp.fsum(a * b for a, b in zip(*args))
            if name == "norm":
                return mp.sqrt(mp.fsum(a * a for a in args[0]))
            if name == "cross":
                a, b = args
                return Vec([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                            a[0] * b[1] - a[1] * b[0]])
            if name == "powi" or name == "powf":
                return args[0] ** args[1]
            return _FUNCS[name](args[0])
        raise ValueError(f"unsupported expression {ast.dump(node)}")

    def _dot(self, node, q, dq, u):
        """Total time derivative along dq: central difference of node at q +- h dq."""
        qp = [a + H * b for a, b in zip(q, dq)]
        qm = [a - H * b for a, b in zip(q, dq)]
        return _scale(_sub_struct(self.value(node, qp, None, u), self.value(node, qm, None, u)),
                      1 / (2 * H))

    def _omega(self, body, q, dq, u):
        """Body-frame angular velocity (3-vector), or the planar rate (scalar)."""
        if "angle" in body:
            return self._dot(body["angle"], q, dq, u)
        R = self.value(body["rotation"], q, None, u)
        Rd = self._dot(body["rotation"], q, dq, u)
        W = _matmul([list(r) for r in zip(*R.rows)], Rd.rows)  # R' Rdot (skew)
        if R.dim == 2:
            return W[1][0]
        return Vec([W[2][1], W[0][2], W[1][0]])

    # ---- energies ---------------------------------------------------------------------------

    def T(self, q, dq, u=()):
        out = mp.fsum(self.value(e, q, dq, u) for e in self.kinetic)
        for body in self.bodies:
            m = self.value(body["mass"], q, None, u)
            cd = self._dot(body["at"], q, dq, u)
            out += m / 2 * mp.fsum(v * v for v in cd)
            W = self._omega(body, q, dq, u)
            I = self.value(body["inertia"], q, None, u)
            if isinstance(W, Vec):
                if isinstance(I, Vec):
                    out += mp.fsum(I[k] * W[k] ** 2 for k in range(3)) / 2
                else:
                    IW = _mul(I, W)
                    out += mp.fsum(a * b for a, b in zip(W, IW)) / 2
            else:
                out += I * W ** 2 / 2
        for mass, at in self.particles:
            cd = self._dot(at, q, dq, u)
            out += self.value(mass, q, None, u) / 2 * mp.fsum(v * v for v in cd)
        return out

    def V(self, q, u=()):
        out = mp.fsum(self.value(e, q, None, u) for e in self.potential)
        if self.gravity is not None:
            g = self.value(self.gravity, q, None, u)
            for mass, at in [(b["mass"], b["at"]) for b in self.bodies] + self.particles:
                c = self.value(at, q, None, u)
                out -= self.value(mass, q, None, u) * mp.fsum(a * b for a, b in zip(g, c))
        return out

    def D(self, q, dq, u=()):
        return mp.fsum(self.value(e, q, dq, u) for e in self.dissipation)

    def Q(self, q, dq, u=()):
        n = self.n
        out = [mp.mpf(0)] * n
        unit = [[mp.mpf(int(i == j)) for j in range(n)] for i in range(n)]
        for kind, F, x in self.forces:
            Fv = self.value(F, q, dq, u)
            for i in range(n):
                d = self._dot(x, q, unit[i], u)
                out[i] += Fv * d if kind == "along" else mp.fsum(a * b for a, b in zip(Fv, d))
        for tau, on, axis in self.torques:
            tv = self.value(tau, q, dq, u)
            body = {"rotation": on}
            for i in range(n):
                W = self._omega(body, q, unit[i], u)
                if isinstance(W, Vec):
                    a = self.value(axis, q, None, u)
                    out[i] += tv * mp.fsum(x * y for x, y in zip(a, W))
                else:
                    out[i] += tv * W
        for name, e in self.gen_forces:
            out[self.coordinates.index(name)] += self.value(e, q, dq, u)
        return out

    # ---- Lagrange's equations by differences ---------------------------------------------

    def _quad_matrix(self, fn, q):
        """Hessian of a quadratic form fn(q, v) in v, by exact polarization."""
        n = self.n
        z = [mp.mpf(0)] * n
        e = [[mp.mpf(int(i == j)) for j in range(n)] for i in range(n)]
        f0 = fn(q, z)
        fi = [fn(q, e[i]) for i in range(n)]
        M = [[None] * n for _ in range(n)]
        for i in range(n):
            M[i][i] = 2 * (fi[i] - f0)
            for j in range(i):
                v = [a + b for a, b in zip(e[i], e[j])]
                M[i][j] = M[j][i] = fn(q, v) - fi[i] - fi[j] + f0
        return M

    def mass(self, q, u=()):
        return self._quad_matrix(lambda qq, v: self.T(qq, v, u), q)

    def damping(self, q, u=()):
        return self._quad_matrix(lambda qq, v: self.D(qq, v, u), q)

    def _grad_dq(self, fn, q, dq):
        """d fn / d dq for fn quadratic in dq: (fn(dq + e) - fn(dq - e)) / 2, exact."""
        out = []
        for i in range(self.n):
            p = list(dq)
            m = list(dq)
            p[i] += 1
            m[i] -= 1
            out.append((fn(q, p) - fn(q, m)) / 2)
        return out

    def grad_q(self, fn, q):
        out = []
        for i in range(self.n):
            p = list(q)
            m = list(q)
            p[i] += H
            m[i] -= H
            out.append((fn(p) - fn(m)) / (2 * H))
        return out

    def hessian_q(self, fn, q):
        n = self.n
        f0 = fn(q)
        Hm = [[None] * n for _ in range(n)]

        def sh(i, a, j=None, b=0):
            x = list(q)
            x[i] += a * H
            if j is not None:
                x[j] += b * H
            return x

        for i in range(n):
            Hm[i][i] = (fn(sh(i, 1)) - 2 * f0 + fn(sh(i, -1))) / H ** 2
            for j in range(i):
                Hm[i][j] = Hm[j][i] = (fn(sh(i, 1, j, 1)) - fn(sh(i, 1, j, -1))
                                       - fn(sh(i, -1, j, 1)) + fn(sh(i, -1, j, -1))) / (4 * H ** 2)
        return Hm

    def forcing(self, q, dq, u=()):
        """f(q, dq, u) of M q'' = f."""
        n = self.n
        Qv = self.Q(q, dq, u)
        gV = self.grad_q(lambda x: self.V(x, u), q)
        gD = self._grad_dq(lambda x, v: self.D(x, v, u), q, dq)
        gT = self.grad_q(lambda x: self.T(x, dq, u), q)
        # (d2T/ddq dq) dq = d/ds [dT/ddq](q + s dq, dq)
        qp = [a + H * b for a, b in zip(q, dq)]
        qm = [a - H * b for a, b in zip(q, dq)]
        pp = self._grad_dq(lambda x, v: self.T(x, v, u), qp, dq)
        pm = self._grad_dq(lambda x, v: self.T(x, v, u), qm, dq)
        mix = [(a - b) / (2 * H) for a, b in zip(pp, pm)]
        return [Qv[i] - gV[i] - gD[i] + gT[i] - mix[i] for i in range(n)]

    def phi(self, q, u=()):
        return [self.value(c, q, None, u) for c in self.constraints]

    def phi_q(self, q):
        m = len(self.constraints)
        cols = self.grad_q(lambda x: mp.matrix(self.phi(x)), q)
        return [[cols[j][i] for j in range(self.n)] for i in range(m)]

    def equilibrium_guess(self):
        q = [mp.mpf(0)] * self.n
        for name, e in self.equilibrium.items():
            q[self.coordinates.index(name)] = self.value(e, q)
        return q


# ---- linear algebra helpers (mpmath) ------------------------------------------------------


def to_float(x):
    if isinstance(x, (list, tuple)):
        return [to_float(v) for v in x]
    if isinstance(x, mp.matrix):
        return [[float(x[i, j]) for j in range(x.cols)] for i in range(x.rows)]
    return float(x)


def null_basis(model, q, independent):
    """N (n x (n - m)) with Phi_q N = 0 and N's independent rows the identity."""
    Pq = mp.matrix(model.phi_q(q))
    ind = [model.coordinates.index(c) for c in independent]
    dep = [i for i in range(model.n) if i not in ind]
    Pd = mp.matrix([[Pq[r, c] for c in dep] for r in range(Pq.rows)])
    Pi = mp.matrix([[Pq[r, c] for c in ind] for r in range(Pq.rows)])
    N = mp.matrix(model.n, len(ind))
    for k, i in enumerate(ind):
        N[i, k] = 1
        if dep:
            x = -mp.lu_solve(Pd, Pi.column(k))
            for r, d in enumerate(dep):
                N[d, k] = x[r]
    return N


def least_squares_multipliers(model, q):
    """lam minimizing |f(q, 0) + Phi_q' lam| (normal equations)."""
    n, m = model.n, len(model.constraints)
    f = mp.matrix(model.forcing(q, [mp.mpf(0)] * n))
    P = mp.matrix(model.phi_q(q))
    return list(mp.lu_solve(P * P.T, -(P * f)))


def solve_dependent(model, q_guess, independent, q_ind):
    """q with the independent coordinates q_ind and phi(q) = 0 (Newton from q_guess)."""
    ind = [model.coordinates.index(c) for c in independent]
    dep = [i for i in range(model.n) if i not in ind]
    q = list(q_guess)
    for k, i in enumerate(ind):
        q[i] = q_ind[k]
    for _ in range(40):
        r = mp.matrix(model.phi(q))
        if mp.norm(r) < mp.mpf(10) ** (-DPS + 5):
            break
        Pq = model.phi_q(q)
        J = mp.matrix([[Pq[a][c] for c in dep] for a in range(len(dep))])
        dx = mp.lu_solve(J, r)
        for k, i in enumerate(dep):
            q[i] -= dx[k]
    else:
        raise RuntimeError("solve_dependent: no convergence")
    return q


def constrained_equilibrium(model, q_guess, tol=None):
    """Solves f(q, 0) + Phi_q' lam = 0, phi(q) = 0 by Newton (differences) from q_guess."""
    n, m = model.n, len(model.constraints)
    # f comes from first differences (truncation ~ H^2 = 1e-24): no residual below that
    tol = tol or mp.mpf("1e-21")

    def F(x):
        q = x[:n]
        lam = x[n:]
        f = model.forcing(q, [mp.mpf(0)] * n)
        Pq = model.phi_q(q) if m else []
        out = [f[i] + mp.fsum(Pq[k][i] * lam[k] for k in range(m)) for i in range(n)]
        return out + model.phi(q)

    x = list(q_guess) + (least_squares_multipliers(model, q_guess) if m else [])
    for _ in range(60):
        r = mp.matrix(F(x))
        if mp.norm(r) < tol:
            break
        J = mp.matrix(n + m, n + m)
        for j in range(n + m):
            xp = list(x)
            xm = list(x)
            xp[j] += H
            xm[j] -= H
            fp, fm = F(xp), F(xm)
            for i in range(n + m):
                J[i, j] = (fp[i] - fm[i]) / (2 * H)
        dx = mp.lu_solve(J, r)
        x = [a - b for a, b in zip(x, dx)]
    else:
        raise RuntimeError("constrained_equilibrium: no convergence")
    return x[:n], x[n:]

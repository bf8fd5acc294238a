/* railmj.sim._native: the wheel-rail force callback in C.
 *
 * The same arithmetic as the plain-float path of railmj/sim/forces.py (make_callback), in
 * the same order, so the two give identical results (tests/test_fast_paths.py); the
 * Python code is the readable reference. Built at install time as an optional
 * extension: without a C compiler railmj uses the Python path.
 *
 * MuJoCo calls mjcb_control(m, d) at every integrator stage. The callback finds the
 * run's plan by the mjData pointer (a small registry, so several MjData may run at
 * once, e.g. on mujoco.rollout's threads) and then
 *   1. sets the spring-damper actuators' controls to their tendons' lengths,
 *   2. writes the run's time-dependent loads (one table row per stage) into
 *      qfrc_applied,
 *   3. adds each wheelset's linear-contact lateral force and yaw moment.
 * No MuJoCo header is needed: every array the callback touches is passed as a pointer
 * when the plan is registered (railmj/sim/native.py finds them). The callback holds no GIL
 * and allocates nothing.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <pythread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <math.h>

#define PLAN_VERSION 2
#define MAX_PLANS 256
#define MAX_WS 64   /* wheelsets of one vehicle */
#define MAX_BOX 512 /* primary suspension ends that follow the wheelsets */
#define PROF_PAR 15 /* railmj.contact.profile_wheelset.NATIVE_PARAMETERS: y0, dy, n, r0, V, W0, M0, G,
                       scale, mu, law, k_A, k_S, onset, k_rail */
#define WALL_NEWTON 8 /* railmj.contact.profile_wheelset.WALL_NEWTON */
#define NPF 9       /* per wheel and slot: r, gamma, p, a1, b1, C11, C22, C23, K */
#define NPOINT 9    /* profile_points' values per wheel and slot */
#define TINY_LOAD 1e-12
#define TINY 1e-300
#define PASSES 3 /* railmj.contact.profile_wheelset.PASSES (the equivalence test compares the paths) */
#define WS_PAR 9 /* e, r0, lam, V, f11, f22, f23, eps, kg */
#define WS_IDX 4 /* iy, ip, dy, dp */
#define WS_TAB 6 /* v, vd, h, hd, ya, curv */

typedef struct {
  const void *key; /* the mjData this plan belongs to (also in keys[]) */
  double *qpos, *qvel, *qfrc, *ctrl;
  const double *ten_length, *time;
  double inv_half;
  int64_t nmax;
  int64_t nload;
  const int64_t *load_dof;
  const double *load_tab; /* (nmax + 1) x nload */
  int64_t nws;
  const int64_t *ws_idx;  /* nws x WS_IDX */
  const double *ws_par;   /* nws x WS_PAR */
  const double *ws_tab;   /* (nmax + 1) x (WS_TAB nws) */
  int64_t nctl;
  const int64_t *ctl_act, *ctl_ten;
  /* profile contact (see railmj/sim/forces.py ForceTables) */
  const int64_t *ws_kind;
  const double *prof_par;     /* nws x PROF_PAR */
  const int64_t *prof_tab;    /* nws addresses of (n x 2 x (2 x 2 x NPF)) node tables
                                 (values, then slopes times the step), 0 if none */
  int64_t nbox;
  const int64_t *box_ws;
  const double *box_par;      /* nbox x 3: k, c, side arm */
  const double *box_tab;      /* (nmax + 1) x (2 nbox): w, w' */
  int64_t nterm;
  const int64_t *term;        /* nterm x 3: box, qadr, dof */
  const double *term_coef;
  double *status;             /* code, time, wheelset, value, side */
} plan_t;

/* The registry. Writers (register/unregister, from Python) hold the mutex; the
 * callback reads without it. An entry never moves: a slot is filled completely before
 * its key is published and its key is cleared before the slot is reused, so a thread
 * stepping its own MjData always finds its own plan while other threads' plans come
 * and go. */
static plan_t plans[MAX_PLANS];
static const void *volatile keys[MAX_PLANS];
static int nslots = 0;
static PyThread_type_lock lock = NULL;

/* Creep forces of the rail on the wheel at one contact point (railmj/contact/profile_wheelset.py
 * ProfileWheelset._creep and railmj/contact/creep.py polach_forces, same operations). */
/* ``pre`` holds what the Polach law needs that does not change between the normal-load
 * passes of one contact (its creepages and axis ratio are fixed, only its load moves):
 * the spin factor k_s and the two creepage norms; pre[0] < 0 until the first call. */
static void creep(int law, double xi_x, double xi_y, double phi, double N, const double *g,
                  double G, double sc, double mu, double kA, double kS, double *pre,
                  double *fx_out, double *fy_out) {
  if (!(N > 0.0)) { /* an unloaded point (a flange not in contact): no creep force */
    *fx_out = 0.0;
    *fy_out = 0.0;
    return;
  }
  const double Np = N;
  const double cr = cbrt(Np);
  const double a = g[3] * cr, b = g[4] * cr;
  const double C11 = g[5], C22 = g[6], C23 = g[7];
  double fx, fy;
  if (law == 0 || law == 1) {
    const double ab = a * b;
    fx = -(sc * G * ab * C11) * xi_x;
    fy = -(sc * G * ab * C22) * xi_y - (sc * G * ab * sqrt(ab) * C23) * phi;
    if (law == 1) {
      const double f0 = sqrt(fx * fx + fy * fy);
      const double u = f0 / (mu * Np);
      const double uc = u < 3.0 ? u : 3.0;
      const double ratio = (1.0 - uc / 3.0 + uc * uc / 27.0) * (3.0 / (u > 3.0 ? u : 3.0));
      fx = fx * ratio;
      fy = fy * ratio;
    }
  } else {
    const double c11 = sc * C11, c22 = sc * C22, c23 = sc * C23;
    if (pre[0] < 0.0) {
      pre[0] = 1.0 + 6.3 * (1.0 - exp(-a / b));
      pre[1] = hypot(xi_x, xi_y);
      pre[2] = hypot(c11 * xi_x, c22 * xi_y);
    }
    const double k_s = pre[0];
    const double eps_pre = M_PI * G * a * b / 4.0;
    const double epsm_pre = 8.0 * b * sqrt(a * b) * G * c23 / (3.0 * k_s);
    const double fys_pre = 9.0 / 16.0 * a * k_s;
    const double q = Np > TINY_LOAD ? Np : TINY_LOAD;
    const double xi_ys = xi_y + phi * a;
    const double xi_yc = fabs(xi_ys) > fabs(xi_y) ? xi_ys : xi_y;
    const double xi_c = hypot(xi_x, xi_yc);
    const double xi = pre[1];
    const double c_xi = pre[2];
    const double mu_q = mu * q;
    const double inv_xi_c = 1.0 / (xi_c > TINY ? xi_c : TINY);
    const double eps = eps_pre * c_xi * xi_c / ((xi > TINY ? xi : TINY) * mu_q);
    const double ka_eps = kA * eps;
    double f = mu_q * (ka_eps / (1.0 + ka_eps * ka_eps) + atan(kS * eps));
    f *= (2.0 / M_PI) * inv_xi_c;
    fx = f * xi_x;
    fy = f * xi_y;
    const double eps_m = epsm_pre * fabs(xi_yc) / mu_q;
    const double dd = 2.0 / (eps_m * eps_m + 1.0);
    const double t = dd * (2.0 - dd);
    const double bracket = eps_m * dd * dd * (dd / 3.0 - 0.5) + t * sqrt(t) / 3.0;
    fy = fy + fys_pre * mu_q * bracket * phi * inv_xi_c;
    fx = -fx;
    fy = -fy;
  }
  *fx_out = fx;
  *fy_out = fy;
}

/* The flange wall's normal force: Hertz in series with the rail's lateral spring
 * (railmj/contact/profile_wheelset.py flange_force, same operations). */
static double flange_force(double delta, double K, double sin_g, double k_rail) {
  if (!(delta > 0.0)) return 0.0; /* the flange not pressed in (the Newton steps keep 0) */
  const double b = pow(K, -2.0 / 3.0);
  const double a = sin_g * sin_g / k_rail;
  const double d = delta > 0.0 ? delta : 0.0;
  const double xh = sqrt(d / b), xr = cbrt(d / (a > 1e-300 ? a : 1e-300));
  double x = xh < xr ? xh : xr;
  for (int i = 0; i < WALL_NEWTON; i++) {
    const double f = a * x * x * x + b * x * x - d;
    const double fp = 3.0 * a * x * x + 2.0 * b * x;
    x = fp > 0.0 ? x - f / fp : x;
  }
  return x * x * x;
}

static void stop(const plan_t *p, double code, int64_t w, double value, double side) {
  if (p->status[0] != 0.0) return;
  p->status[1] = *p->time;
  p->status[2] = (double)w;
  p->status[3] = value;
  p->status[4] = side;
  p->status[0] = code;
}

/* Lateral force and yaw moment of the rails on a wheelset with profile contact
 * (ProfileWheelset.contact_forces, same operations in the same order). */
static void profile_forces(const plan_t *p, int64_t w, double yr, double psi, double ydot,
                           double psidot, double kap, double dW, double dM, double *lat_out,
                           double *yaw_out, double *points) {
  const double *c = p->prof_par + PROF_PAR * w;
  const double y0 = c[0], dy = c[1], r0 = c[3], V = c[4];
  const int64_t n = (int64_t)c[2];
  const double W = c[5] + dW, M = c[6] + dM, G = c[7], sc = c[8], mu = c[9];
  const int law = (int)c[10];
  const double kA = c[11], kS = c[12], y_on = c[13], k_rail = c[14];
  const double *pts = (const double *)(intptr_t)p->prof_tab[w];
  const double hi_y = y0 + (double)(n - 1) * dy;
  if (!(yr >= y0 && yr <= hi_y)) {
    stop(p, 1.0, w, yr, 0.0);
    yr = yr > y0 ? hi_y : y0;
  }
  double u = (yr - y0) / dy;
  u = u < 0.0 ? 0.0 : (u > (double)(n - 1) ? (double)(n - 1) : u);
  int64_t i = (int64_t)u;
  if (i > n - 2) i = n - 2;
  const double x = u - (double)i, omx = 1.0 - x;
  const double h00 = (1.0 + 2.0 * x) * omx * omx, h10 = x * omx * omx;
  const double h01 = x * x * (3.0 - 2.0 * x), h11 = x * x * (x - 1.0);
  double g[2][2][NPF];
  const int m = 4 * NPF; /* a node: m values, then m slopes times the step */
  const double *lo = pts + i * (2 * m), *hi = lo + 2 * m;
  for (int k = 0; k < m; k++)
    (&g[0][0][0])[k] = h00 * lo[k] + h10 * lo[m + k] + h01 * hi[k] + h11 * hi[m + k];
  double cg[2][2], sg[2][2], xx[2][2], xy[2][2], ph[2][2], wall[2][2], az[2][2], ay[2][2];
  const double rate = psidot / V, lat = ydot / V - psi;
  for (int s = 0; s < 2; s++) {
    const double sgn = s == 0 ? 1.0 : -1.0;
    for (int j = 0; j < 2; j++) {
      const double r = g[s][j][0], gam = g[s][j][1], pa = g[s][j][2];
      cg[s][j] = cos(gam);
      sg[s][j] = sin(gam);
      xx[s][j] = -sgn * pa * (rate + kap) - (r - r0) / r0;
      xy[s][j] = lat / cg[s][j];
      ph[s][j] = -sgn * sg[s][j] / r + cg[s][j] * rate;
      az[s][j] = sgn * (pa * cg[s][j] - r * sg[s][j]);
      ay[s][j] = pa * sg[s][j] + r * cg[s][j];
    }
    /* the flange wall: pressed in along its normal by the shift beyond the onset */
    double over = s == 0 ? yr - y_on : -yr - y_on;
    over = over > 0.0 ? over : 0.0;
    const double delta = over * sg[s][1];
    wall[s][0] = 0.0;
    wall[s][1] = flange_force(delta, g[s][1][8], sg[s][1], k_rail);
  }
  double kap_[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
  double pre[2][2][3] = {{{-1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}}, {{-1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}}};
  double Fx[2][2], Fy[2][2], N[2][2];
  for (int pass = 0; pass <= PASSES; pass++) {
    double cz[2], mz[2], bz = W, bm = M;
    for (int s = 0; s < 2; s++) {
      const double sgn = s == 0 ? 1.0 : -1.0;
      double c1[2], c2[2];
      for (int j = 0; j < 2; j++) {
        c1[j] = cg[s][j] + sgn * kap_[s][j] * sg[s][j];
        c2[j] = az[s][j] + kap_[s][j] * ay[s][j];
      }
      cz[s] = c1[0]; /* the tread carries the wheel's unknown load, the flange the wall */
      mz[s] = c2[0];
      bz -= wall[s][0] * c1[0] + wall[s][1] * c1[1];
      bm -= wall[s][0] * c2[0] + wall[s][1] * c2[1];
    }
    const double det = cz[0] * mz[1] - cz[1] * mz[0];
    double Nw[2];
    Nw[0] = (bz * mz[1] - cz[1] * bm) / det;
    Nw[1] = (cz[0] * bm - mz[0] * bz) / det;
    for (int s = 0; s < 2; s++) {
      if (Nw[s] < 0.0) {
        stop(p, 2.0, w, Nw[s], (double)s);
        Nw[s] = 0.0;
      }
      N[s][0] = Nw[s] + wall[s][0];
      N[s][1] = wall[s][1];
      for (int j = 0; j < 2; j++) {
        creep(law, xx[s][j], xy[s][j], ph[s][j], N[s][j], g[s][j], G, sc, mu, kA, kS,
              pre[s][j], &Fx[s][j], &Fy[s][j]);
        kap_[s][j] = N[s][j] > 0.0 ? Fy[s][j] / N[s][j] : 0.0;
      }
    }
  }
  double latf = 0.0, yaw = 0.0;
  for (int s = 0; s < 2; s++) {
    const double sgn = s == 0 ? 1.0 : -1.0;
    for (int j = 0; j < 2; j++) {
      latf += -sgn * N[s][j] * sg[s][j] + Fy[s][j] * cg[s][j];
      yaw += -sgn * g[s][j][2] * Fx[s][j];
    }
  }
  *lat_out = latf;
  *yaw_out = yaw;
  if (points != NULL) { /* per wheel and slot: N, Fx, Fy, xi_x, xi_y, phi, gamma, r, p */
    for (int s = 0; s < 2; s++)
      for (int j = 0; j < 2; j++) {
        double *o = points + NPOINT * (2 * s + j);
        o[0] = N[s][j], o[1] = Fx[s][j], o[2] = Fy[s][j];
        o[3] = xx[s][j], o[4] = xy[s][j], o[5] = ph[s][j];
        o[6] = g[s][j][1], o[7] = g[s][j][0], o[8] = g[s][j][2];
      }
  }
}

static void control(const void *m, void *d) {
  (void)m;
  const plan_t *p = NULL;
  for (int i = 0; i < nslots; i++) {
    if (keys[i] == d) {
      p = &plans[i];
      break;
    }
  }
  if (p == NULL) return;
  for (int64_t i = 0; i < p->nctl; i++) p->ctrl[p->ctl_act[i]] = p->ten_length[p->ctl_ten[i]];
  int64_t k = (int64_t)(*p->time * p->inv_half + 0.5);
  if (k > p->nmax) k = p->nmax;
  double *f = p->qfrc;
  const double *load = p->load_tab + k * p->nload;
  for (int64_t j = 0; j < p->nload; j++) f[p->load_dof[j]] = load[j];
  const double *row = p->ws_tab + k * (WS_TAB * p->nws);
  double dW[MAX_WS], dM[MAX_WS];
  if (p->nbox) {
    double u[MAX_BOX], ud[MAX_BOX];
    for (int64_t b = 0; b < p->nbox; b++) u[b] = ud[b] = 0.0;
    for (int64_t t = 0; t < p->nterm; t++) {
      const int64_t *tr = p->term + 3 * t;
      u[tr[0]] += p->term_coef[t] * p->qpos[tr[1]];
      ud[tr[0]] += p->term_coef[t] * p->qvel[tr[2]];
    }
    for (int64_t w = 0; w < p->nws; w++) dW[w] = dM[w] = 0.0;
    const double *brow = p->box_tab + k * (2 * p->nbox);
    for (int64_t b = 0; b < p->nbox; b++) {
      const double *bp = p->box_par + 3 * b;
      const double fb = -(bp[0] * (u[b] - brow[2 * b]) + bp[1] * (ud[b] - brow[2 * b + 1]));
      dW[p->box_ws[b]] += fb;
      dM[p->box_ws[b]] += bp[2] * fb;
    }
  } else {
    for (int64_t w = 0; w < p->nws; w++) dW[w] = dM[w] = 0.0;
  }
  for (int64_t w = 0; w < p->nws; w++) {
    const int64_t *ix = p->ws_idx + WS_IDX * w;
    if (p->ws_kind[w] == 1) {
      const double *r = row + WS_TAB * w;
      const double y = p->qpos[ix[0]] - r[0];
      const double ydot = p->qvel[ix[2]] - r[1];
      const double psi = p->qpos[ix[1]] - r[2];
      const double psidot = p->qvel[ix[3]] - r[3];
      double lat, yaw;
      if (p->status[0] != 0.0) continue; /* the run stops at the end of this chunk */
      profile_forces(p, w, y - r[4], psi, ydot, psidot, r[5], dW[w], dM[w], &lat, &yaw, NULL);
      f[ix[2]] += lat;
      f[ix[3]] += yaw;
      continue;
    }
    const double *c = p->ws_par + WS_PAR * w;
    const double *r = row + WS_TAB * w;
    const double e = c[0], r0 = c[1], lam = c[2], V = c[3];
    const double f11 = c[4], f22 = c[5], f23 = c[6], eps = c[7], kg = c[8];
    double y = p->qpos[ix[0]] - r[0];
    double ydot = p->qvel[ix[2]] - r[1];
    double psi = p->qpos[ix[1]] - r[2];
    double psidot = p->qvel[ix[3]] - r[3];
    double yr = y - r[4];
    double a = e * psidot / V + lam * yr / r0 + e * r[5];
    double xi_y = ydot / V - psi;
    double phi = -eps * yr / (r0 * e);
    double fy = -f22 * xi_y - f23 * phi;
    double fx_l = -f11 * -a;
    double fx_r = -f11 * a;
    f[ix[2]] += (fy + fy) + -kg * yr;
    f[ix[3]] += e * (fx_r - fx_l);
  }
}

static const void *ptr(int64_t v) { return (const void *)(intptr_t)v; }

/* register(plan_address) -> None: plan is an int64 array, see railmj/sim/native.py */
static PyObject *py_register(PyObject *self, PyObject *args) {
  (void)self;
  unsigned long long addr;
  if (!PyArg_ParseTuple(args, "K", &addr)) return NULL;
  const int64_t *I = (const int64_t *)(uintptr_t)addr;
  if (I[0] != PLAN_VERSION) {
    PyErr_Format(PyExc_ValueError, "railmj.sim._native: plan version %lld, expected %d",
                 (long long)I[0], PLAN_VERSION);
    return NULL;
  }
  plan_t p;
  p.key = ptr(I[1]);
  p.qpos = (double *)ptr(I[2]);
  p.qvel = (double *)ptr(I[3]);
  p.qfrc = (double *)ptr(I[4]);
  p.ctrl = (double *)ptr(I[5]);
  p.ten_length = (const double *)ptr(I[6]);
  p.time = (const double *)ptr(I[7]);
  p.nmax = I[8];
  p.nload = I[9];
  p.load_dof = (const int64_t *)ptr(I[10]);
  p.load_tab = (const double *)ptr(I[11]);
  p.nws = I[12];
  p.ws_idx = (const int64_t *)ptr(I[13]);
  p.ws_par = (const double *)ptr(I[14]);
  p.ws_tab = (const double *)ptr(I[15]);
  p.nctl = I[16];
  p.ctl_act = (const int64_t *)ptr(I[17]);
  p.ctl_ten = (const int64_t *)ptr(I[18]);
  memcpy(&p.inv_half, &I[19], sizeof(double));
  p.ws_kind = (const int64_t *)ptr(I[20]);
  p.prof_par = (const double *)ptr(I[21]);
  p.prof_tab = (const int64_t *)ptr(I[22]);
  p.nbox = I[23];
  p.box_ws = (const int64_t *)ptr(I[24]);
  p.box_par = (const double *)ptr(I[25]);
  p.box_tab = (const double *)ptr(I[26]);
  p.nterm = I[27];
  p.term = (const int64_t *)ptr(I[28]);
  p.term_coef = (const double *)ptr(I[29]);
  p.status = (double *)ptr(I[30]);
  if (p.nws > MAX_WS || p.nbox > MAX_BOX) {
    PyErr_Format(PyExc_ValueError, "railmj.sim._native: at most %d wheelsets and %d boxes",
                 MAX_WS, MAX_BOX);
    return NULL;
  }
  PyThread_acquire_lock(lock, WAIT_LOCK);
  int slot = -1;
  for (int i = 0; i < nslots; i++) {
    if (keys[i] == p.key) {
      PyThread_release_lock(lock);
      PyErr_SetString(PyExc_RuntimeError, "railmj.sim._native: this MjData already has a plan");
      return NULL;
    }
    if (keys[i] == NULL && slot < 0) slot = i;
  }
  if (slot < 0) {
    if (nslots >= MAX_PLANS) {
      PyThread_release_lock(lock);
      PyErr_SetString(PyExc_RuntimeError, "railmj.sim._native: too many runs registered at once");
      return NULL;
    }
    slot = nslots;
  }
  plans[slot] = p;
  __sync_synchronize(); /* the plan is complete before its key is visible */
  keys[slot] = p.key;
  if (slot == nslots) nslots++;
  PyThread_release_lock(lock);
  Py_RETURN_NONE;
}

/* unregister(data_address) -> None */
static PyObject *py_unregister(PyObject *self, PyObject *args) {
  (void)self;
  unsigned long long addr;
  if (!PyArg_ParseTuple(args, "K", &addr)) return NULL;
  const void *key = (const void *)(uintptr_t)addr;
  PyThread_acquire_lock(lock, WAIT_LOCK);
  for (int i = 0; i < nslots; i++) {
    if (keys[i] == key) {
      keys[i] = NULL;
      break;
    }
  }
  while (nslots > 0 && keys[nslots - 1] == NULL) nslots--;
  PyThread_release_lock(lock);
  Py_RETURN_NONE;
}

static PyObject *py_callback_address(PyObject *self, PyObject *args) {
  (void)self;
  (void)args;
  return PyLong_FromUnsignedLongLong((unsigned long long)(uintptr_t)&control);
}

static PyObject *py_registered(PyObject *self, PyObject *args) {
  (void)self;
  (void)args;
  long n = 0;
  for (int i = 0; i < nslots; i++) n += keys[i] != NULL;
  return PyLong_FromLong(n);
}

/* profile_points(par, tab, n, yr, psi, ydot, psidot, kap, dW, dM, out, status) -> None:
 * the contact of one profile wheelset at n states (the outputs of a run, evaluated as
 * its force callback computed them); every argument after n is the address of a
 * float64 array: par (PROF_PAR), tab (the node table), seven inputs (n), out
 * (n x 2 x 2 x NPOINT) and status (5: code, sample, 0, value, side). */
static PyObject *py_profile_points(PyObject *self, PyObject *args) {
  (void)self;
  long long par, tab, n, in[7], out, status;
  if (!PyArg_ParseTuple(args, "LLLLLLLLLLLL", &par, &tab, &n, &in[0], &in[1], &in[2], &in[3],
                        &in[4], &in[5], &in[6], &out, &status))
    return NULL;
  plan_t q;
  memset(&q, 0, sizeof q);
  int64_t tabs[1] = {(int64_t)tab};
  double t = 0.0;
  q.prof_par = (const double *)ptr(par);
  q.prof_tab = tabs;
  q.status = (double *)(intptr_t)status;
  q.time = &t;
  const double *v[7];
  for (int k = 0; k < 7; k++) v[k] = (const double *)ptr(in[k]);
  double *o = (double *)(intptr_t)out;
  Py_BEGIN_ALLOW_THREADS;
  for (long long i = 0; i < n; i++) {
    double lat, yaw;
    t = (double)i;
    profile_forces(&q, 0, v[0][i], v[1][i], v[2][i], v[3][i], v[4][i], v[5][i], v[6][i], &lat,
                   &yaw, o + 4 * NPOINT * i);
  }
  Py_END_ALLOW_THREADS;
  Py_RETURN_NONE;
}

/* central_columns(forward, m, d, time, vec, n, skip, qacc, nv, act_dot, na, out, ld, step)
 * -> None: the linear analysis's central differences of the accelerations and the
 * activation rates over the n entries of one block of the state (vec: the address of
 * d->qpos, d->qvel or d->act), done in C: for each entry i, vec[i] = +step, then -step,
 * each followed by forward(m, d, skip, 1) (MuJoCo's mj_forwardSkip without the sensors,
 * at time 0), and
 * column i of out (rows nv + na, leading dimension ld) = (f+ - f-) / (2 step); vec[i]
 * back at 0. The same operations in the same order as the Python loop of
 * railmj.analysis.linear, so the same bits. */
typedef void (*forward_fn)(const void *m, void *d, int skipstage, int skipsensor);

static PyObject *py_central_columns(PyObject *self, PyObject *args) {
  (void)self;
  long long fwd, m, d, tim, vec, n, skip, qacc, nv, act_dot, na, out, ld;
  double step;
  if (!PyArg_ParseTuple(args, "LLLLLLLLLLLLLd", &fwd, &m, &d, &tim, &vec, &n, &skip, &qacc,
                        &nv, &act_dot, &na, &out, &ld, &step))
    return NULL;
  forward_fn forward = (forward_fn)(intptr_t)fwd;
  double *v = (double *)(intptr_t)vec, *t = (double *)(intptr_t)tim;
  const double *qa = (const double *)(intptr_t)qacc, *ad = (const double *)(intptr_t)act_dot;
  double *o = (double *)(intptr_t)out;
  long long nva = nv + na;
  double *fp = (double *)malloc(sizeof(double) * (size_t)(nva > 0 ? nva : 1));
  if (fp == NULL) return PyErr_NoMemory();
  const double h2 = 2.0 * step;
  for (long long i = 0; i < n; i++) {
    v[i] = step;
    *t = 0.0;
    forward((const void *)(intptr_t)m, (void *)(intptr_t)d, (int)skip, 1);
    for (long long r = 0; r < nv; r++) fp[r] = qa[r];
    for (long long r = 0; r < na; r++) fp[nv + r] = ad[r];
    v[i] = -step;
    *t = 0.0;
    forward((const void *)(intptr_t)m, (void *)(intptr_t)d, (int)skip, 1);
    for (long long r = 0; r < nv; r++) o[r * ld + i] = (fp[r] - qa[r]) / h2;
    for (long long r = 0; r < na; r++) o[(nv + r) * ld + i] = (fp[nv + r] - ad[r]) / h2;
    v[i] = 0.0;
  }
  free(fp);
  Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"profile_points", py_profile_points, METH_VARARGS,
     "The contact points of a profile wheelset at many states (see the C source)."},
    {"central_columns", py_central_columns, METH_VARARGS,
     "Central differences of the accelerations over one state block (see the C source)."},
    {"register", py_register, METH_VARARGS, "Register a run plan (address of its int64 array)."},
    {"unregister", py_unregister, METH_VARARGS, "Remove the plan of an mjData (its address)."},
    {"callback_address", py_callback_address, METH_NOARGS, "Address of the C callback."},
    {"registered", py_registered, METH_NOARGS, "Number of plans registered."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_native", "railmj's wheel-rail force callback in C.", -1, methods,
};

PyMODINIT_FUNC PyInit__native(void) {
  if (lock == NULL) lock = PyThread_allocate_lock();
  if (lock == NULL) return PyErr_NoMemory();
  PyObject *mod = PyModule_Create(&module);
  if (mod) PyModule_AddIntConstant(mod, "PLAN_VERSION", PLAN_VERSION);
  return mod;
}

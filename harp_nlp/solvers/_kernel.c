/* The compiled closed-form kernel of harp_nlp: a CPython extension on the buffer protocol only,
 * and a thin wrapper over the C library harp_nlp/c/harp_payload.c, which it #includes (one C
 * implementation of the closed form; setup.py puts harp_nlp/c on the include path).
 *
 * snakes()    payload_batch's kinematics, wrenches and payloads of B snakes
 * one()       one snake from a context packed once (ValidityChecker, one-snake payload_batch)
 * joints()    first_slip's payloads of joints from their wrenches
 * polynomials(), rates()   for the tests and the benchmark's bound
 *
 * A joint the library does not finish (an intermediate not finite, which checked input does
 * not reach) is flagged FLAG_NUMPY and left to the numpy code. tests/test_kernel.py and
 * tests/test_clib.py pin kernel, library and numpy together.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include "harp_payload.c"

#include <time.h>
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* -- Python glue ------------------------------------------------------------------------------ */
typedef struct { Py_buffer view; int held; } Buf;

static int get(PyObject *o, Buf *b, Py_ssize_t n, const char *fmt, int writable, const char *name)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(o, &b->view, flags) < 0) return -1;
    b->held = 1;
    const char *f = b->view.format ? b->view.format : "B";
    if (f[0] == '<' || f[0] == '=' || f[0] == '@') f++;
    if (strcmp(f, fmt) != 0 || b->view.len != n * b->view.itemsize) {
        PyErr_Format(PyExc_ValueError, "_kernel: %s: expected %zd items of format '%s'", name, n, fmt);
        return -1;
    }
    return 0;
}

static void release(Buf *b, int count)
{
    for (int k = 0; k < count; k++)
        if (b[k].held) PyBuffer_Release(&b[k].view);
}

#define D(b) ((double *)(b).view.buf)

static const char snakes_doc[] =
    "snakes(B, n, K, rows, load_cap, state, phi, theta, T, u, g, point, robot, payload, flags, binding,\n"
    "       wrench, tensions[, one_by_one, load_link, nloads, lrows, loads])\n"
    "Payloads of B snakes of n joints and K tendons; robot has `rows` rows (1 or B) of 11 + 2K numbers;\n"
    "wrench (B, n, 22) receives the joint wrenches and tensions (B, n, K) the segment tensions, or None;\n"
    "one_by_one: without the library's block loops (the same numbers; the benchmark's reference);\n"
    "load_link: the payload's link (0: the distal link); loads: (lrows, nloads, 10) doubles, lrows 1 or B,\n"
    "each load link, point[3], force[3], moment[3] (checked by the caller).";

static PyObject *snakes(PyObject *self, PyObject *args)
{
    (void)self;
    Py_ssize_t B, n, K, rows;
    double load_cap;
    int state, one_by_one = 0, load_link = 0;
    Py_ssize_t nloads = 0, lrows = 1;
    PyObject *o[12], *oloads = Py_None;
    if (!PyArg_ParseTuple(args, "nnnndiOOOOOOOOOOOO|pinnO", &B, &n, &K, &rows, &load_cap, &state, &o[0], &o[1],
                          &o[2], &o[3], &o[4], &o[5], &o[6], &o[7], &o[8], &o[9], &o[10], &o[11], &one_by_one,
                          &load_link, &nloads, &lrows, &oloads))
        return NULL;
    if (B < 0 || n < 1 || n > HARP_MAX_LINKS || K < 1 || K > HARP_MAX_TENDONS || (rows != 1 && rows != B) ||
        load_link < 0 || load_link > n || nloads < 0 || nloads > HARP_MAX_LOADS || (lrows != 1 && lrows != B) ||
        (nloads > 0 && oloads == Py_None)) {
        PyErr_SetString(PyExc_ValueError, "_kernel.snakes: bad sizes");
        return NULL;
    }
    Py_ssize_t RW = ROBOT_FIXED + 2 * K;
    Buf b[12];
    memset(b, 0, sizeof b);
    const char *names[12] = {"phi", "theta", "T", "u", "g", "point", "robot", "payload", "flags", "binding",
                             "wrench", "tensions"};
    Py_ssize_t sizes[12] = {B * n, B * n, B * K, B * 3, B * 3, B * 3, rows * RW, B * n, B * n, B,
                            B * n * NWRENCH, B * n * K};
    const char *fmts[12] = {"d", "d", "d", "d", "d", "d", "d", "d", "B", "b", "d", "d"};
    for (int k = 0; k < 12; k++) {
        if (k >= 10 && o[k] == Py_None) continue;           /* not asked for */
        if (get(o[k], &b[k], sizes[k], fmts[k], k >= 7, names[k]) < 0) { release(b, 12); return NULL; }
    }
    Buf lb;
    memset(&lb, 0, sizeof lb);
    if (nloads > 0) {
        if (get(oloads, &lb, lrows * nloads * LOAD_DOUBLES, "d", 0, "loads") < 0) {
            release(b, 12); release(&lb, 1); return NULL;
        }
        if (!packed_links_ok(D(lb), (long)(lrows * nloads), (int)n)) {
            release(b, 12); release(&lb, 1);
            PyErr_SetString(PyExc_ValueError, "_kernel.snakes: a load's link is not in [1, n]");
            return NULL;
        }
    }
    double *work = PyMem_Malloc(sizeof(double) * WORK_PER_LINK * (size_t)(n + 1));
    if (!work) { release(b, 12); release(&lb, 1); return PyErr_NoMemory(); }
    unsigned char *flags = (unsigned char *)b[8].view.buf;
    signed char *binding = (signed char *)b[9].view.buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t s = 0; s < B; s++) {
        Snake sn = {D(b[6]) + (rows == 1 ? 0 : s * RW), (int)n, (int)K, state, load_cap, one_by_one, load_link,
                    (int)nloads, nloads ? D(lb) + (lrows == 1 ? 0 : s * nloads * LOAD_DOUBLES) : NULL};
        Out out = {D(b[7]) + s * n, flags + s * n, b[11].held ? D(b[11]) + s * n * K : NULL,
                   b[10].held ? D(b[10]) + s * n * NWRENCH : NULL, -1, NO_BINDING, 1, 0};
        snake_core(&sn, D(b[0]) + s * n, D(b[1]) + s * n, D(b[2]) + s * K, D(b[3]) + 3 * s, D(b[4]) + 3 * s,
                   D(b[5]) + 3 * s, work, &out);
        binding[s] = (signed char)out.binding;
    }
    Py_END_ALLOW_THREADS
    PyMem_Free(work);
    release(b, 12);
    release(&lb, 1);
    Py_RETURN_NONE;
}

/* -- one snake, from a context packed once -------------------------------------------------- */
/* context (doubles): n, K, state, load_cap, max_bend, u[3], g[3], point[3], load_link, nloads, T[K],
 * robot row, loads (nloads x 10) */
#define CTX_FIXED 16

static const char one_doc[] =
    "one(context, phi, theta[, per_link]) -> (payload, weakest_link, binding) or a negative int\n"
    "One snake; context: bytes of 16 + 3K + 11 + 10 nloads doubles (kernel.context). phi, theta are checked\n"
    "(finite, within 1e6 rad and the joint limit): a negative harp_payload code where they fail.\n"
    "binding: the constraint code at the weakest joint (-1 where unbounded); per_link: n doubles.";

static PyObject *one(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *octx, *ophi, *otheta, *oper = NULL;
    if (!PyArg_ParseTuple(args, "OOO|O", &octx, &ophi, &otheta, &oper)) return NULL;
    Py_buffer c, p, t, q;
    if (PyObject_GetBuffer(octx, &c, PyBUF_C_CONTIGUOUS) < 0) return NULL;
    const double *ctx = (const double *)c.buf;
    int n = c.len >= (Py_ssize_t)sizeof(double) * CTX_FIXED ? (int)ctx[0] : 0, K = n ? (int)ctx[1] : 0;
    int nl = n ? (int)ctx[15] : 0;
    if (c.len < (Py_ssize_t)sizeof(double) * CTX_FIXED || n < 1 || n > HARP_MAX_LINKS || K < 1 ||
        K > HARP_MAX_TENDONS || nl < 0 || nl > HARP_MAX_LOADS || ctx[14] < 0 || ctx[14] > n ||
        c.len != (Py_ssize_t)sizeof(double) * (CTX_FIXED + K + ROBOT_FIXED + 2 * K + LOAD_DOUBLES * nl)) {
        PyBuffer_Release(&c);
        PyErr_SetString(PyExc_ValueError, "_kernel.one: bad context");
        return NULL;
    }
    if (PyObject_GetBuffer(ophi, &p, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) { PyBuffer_Release(&c); return NULL; }
    if (PyObject_GetBuffer(otheta, &t, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
        PyBuffer_Release(&c); PyBuffer_Release(&p); return NULL;
    }
    int have_q = 0;
    if (oper && oper != Py_None) {
        if (PyObject_GetBuffer(oper, &q, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) < 0) {
            PyBuffer_Release(&c); PyBuffer_Release(&p); PyBuffer_Release(&t); return NULL;
        }
        have_q = 1;
    }
    PyObject *result = NULL;
    Py_ssize_t need = (Py_ssize_t)sizeof(double) * n;
    if (p.len != need || t.len != need || (have_q && q.len != need) || strcmp(p.format ? p.format : "B", "d") ||
        strcmp(t.format ? t.format : "B", "d") || (have_q && strcmp(q.format ? q.format : "B", "d"))) {
        PyErr_Format(PyExc_ValueError, "_kernel.one: phi, theta (and per_link) must be %d doubles", n);
        goto done;
    }
    const double *T = ctx + CTX_FIXED, *row = ctx + CTX_FIXED + K;
    if (!packed_links_ok(row + ROBOT_FIXED + 2 * K, nl, n)) {
        PyErr_SetString(PyExc_ValueError, "_kernel.one: a load's link is not in [1, n]");
        goto done;
    }
    int rc = check_shape(n, 0, ctx[4], (const double *)p.buf, (const double *)t.buf, T);
    if (rc) { result = PyLong_FromLong(rc); goto done; }
    double small[WORK_PER_LINK * 65], per[64], *work = small, *pl = have_q ? (double *)q.buf : per;
    if (n > 64) {
        work = PyMem_Malloc(sizeof(double) * WORK_PER_LINK * (size_t)(n + 1));
        if (!have_q) pl = PyMem_Malloc(sizeof(double) * (size_t)n);
        if (!work || !pl) { PyErr_NoMemory(); goto freed; }
    }
    Snake sn = {row, n, K, (int)ctx[2], ctx[3], 0, (int)ctx[14], nl, row + ROBOT_FIXED + 2 * K};
    Out out = {pl, NULL, NULL, NULL, -1, NO_BINDING, 1, 0};
    snake_core(&sn, (const double *)p.buf, (const double *)t.buf, T, ctx + 5, ctx + 8, ctx + 11, work, &out);
    if (out.flagged) result = PyLong_FromLong(HARP_ENUMERIC);
    else {
        double best = out.weakest >= 0 ? pl[out.weakest] : INFINITY;
        result = Py_BuildValue("dii", best, isfinite(best) ? out.weakest + 1 : 0, out.binding);
    }
freed:
    if (n > 64) {
        PyMem_Free(work == small ? NULL : work);
        if (!have_q && pl != per) PyMem_Free(pl);
    }
done:
    PyBuffer_Release(&c);
    PyBuffer_Release(&p);
    PyBuffer_Release(&t);
    if (have_q) PyBuffer_Release(&q);
    return result;
}

static const char payload1_doc[] =
    "payload1(row, n, K, state, load_cap, max_bend, phi, theta, T, u, g, point, per_link[, load_link, nloads,\n"
    "         loads])\n"
    "-> (payload, weakest_link, binding) or a negative harp_payload code: one snake with every\n"
    "array input checked here (phi, theta n doubles; T K; u, g, point 3; u is normalised here); loads:\n"
    "nloads x 10 doubles (link, point, force, moment), checked by the caller.";

static int doubles(PyObject *o, Py_buffer *b, Py_ssize_t n, int writable)
{
    if (PyObject_GetBuffer(o, b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)) < 0)
        return -1;
    const char *f = b->format ? b->format : "B";
    if (f[0] == '<' || f[0] == '=' || f[0] == '@') f++;
    if (strcmp(f, "d") != 0 || b->len != n * (Py_ssize_t)sizeof(double)) {
        PyBuffer_Release(b);
        return 1;                                         /* not this shape: the caller's slow path */
    }
    return 0;
}

static PyObject *payload1(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *orow, *o[7];
    int n, K, state, load_link = 0, nloads = 0;
    double load_cap, max_bend;
    PyObject *oloads = Py_None;
    if (!PyArg_ParseTuple(args, "OiiiddOOOOOOO|iiO", &orow, &n, &K, &state, &load_cap, &max_bend, &o[0], &o[1],
                          &o[2], &o[3], &o[4], &o[5], &o[6], &load_link, &nloads, &oloads))
        return NULL;
    if (n < 1 || n > HARP_MAX_LINKS || K < 1 || K > HARP_MAX_TENDONS || load_link < 0 || load_link > n ||
        nloads < 0 || nloads > HARP_MAX_LOADS || (nloads > 0 && oloads == Py_None)) {
        PyErr_SetString(PyExc_ValueError, "_kernel.payload1: bad sizes");
        return NULL;
    }
    Py_buffer b[9];
    Py_ssize_t sizes[9] = {ROBOT_FIXED + 2 * K, n, n, K, 3, 3, 3, n, LOAD_DOUBLES * nloads};
    PyObject *objs[9] = {orow, o[0], o[1], o[2], o[3], o[4], o[5], o[6], oloads};
    int got = 0, rc = 0, want = nloads > 0 ? 9 : 8;
    for (; got < want; got++) {
        rc = doubles(objs[got], &b[got], sizes[got], got == 7);
        if (rc) break;
    }
    PyObject *result = NULL;
    if (rc < 0) {                                         /* no buffer: the caller's slow path */
        PyErr_Clear();
        result = PyLong_FromLong(HARP_ENULL);
    } else if (rc > 0) {
        result = PyLong_FromLong(HARP_ENULL);
    } else {
        const double *phi = b[1].buf, *theta = b[2].buf, *T = b[3].buf, *dir = b[4].buf, *g = b[5].buf,
                     *pt = b[6].buf;
        double *per = b[7].buf, u[3];
        int code = check_shape(n, K, max_bend, phi, theta, T);
        if (!code && nloads > 0 && !packed_links_ok((const double *)b[8].buf, nloads, n)) code = HARP_ELOADS_LINK;
        for (int a = 0; a < 3 && !code; a++) {
            if (!bounded(dir[a])) code = HARP_EDIRECTION;
            else if (!bounded(pt[a])) code = HARP_EPOINT;
            else if (!bounded(g[a])) code = HARP_EGRAVITY;
        }
        double nu = norm3(dir);
        if (!code && !(nu > 1e-12)) code = HARP_EZERO_DIRECTION;
        if (code) result = PyLong_FromLong(code);
        else {
            for (int a = 0; a < 3; a++) u[a] = dir[a] / nu;
            double small[WORK_PER_LINK * 65], *work = n > 64 ? PyMem_Malloc(sizeof(double) * WORK_PER_LINK * (size_t)(n + 1)) : small;
            if (!work) result = PyErr_NoMemory();
            else {
                Snake sn = {b[0].buf, n, K, state, load_cap, 0, load_link, nloads,
                            nloads > 0 ? (const double *)b[8].buf : NULL};
                Out out = {per, NULL, NULL, NULL, -1, NO_BINDING, 1, 0};
                snake_core(&sn, phi, theta, T, u, g, pt, work, &out);
                if (work != small) PyMem_Free(work);
                if (out.flagged) result = PyLong_FromLong(HARP_ENUMERIC);
                else {
                    double best = out.weakest >= 0 ? per[out.weakest] : INFINITY;
                    result = Py_BuildValue("dii", best, isfinite(best) ? out.weakest + 1 : 0, out.binding);
                }
            }
        }
    }
    for (int k = 0; k < got; k++) PyBuffer_Release(&b[k]);
    return result;
}

static const char time_payload_doc[] =
    "time_payload(robot, angles, B, phi, theta, T, u, repeat) -> (best seconds for the B snakes, payload sum)\n"
    "The C library's own time: harp_payload (the public API, its checks included) on B snakes in turn,\n"
    "best of `repeat` rounds. robot: (links, L, r, d, ro, rc, mu, mass, mu_t, com x, y, z); angles: K rad.";

static PyObject *time_payload(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *orob, *oang, *o[4];
    Py_ssize_t B;
    int repeat;
    if (!PyArg_ParseTuple(args, "OOnOOOOi", &orob, &oang, &B, &o[0], &o[1], &o[2], &o[3], &repeat)) return NULL;
    harp_robot r;
    harp_load l;
    double v[12];
    if (!PyArg_ParseTuple(orob, "dddddddddddd", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8],
                          &v[9], &v[10], &v[11]))
        return NULL;
    Py_ssize_t K = PySequence_Size(oang);
    if (K < 3 || K > HARP_MAX_TENDONS || B < 1 || repeat < 1) {
        PyErr_SetString(PyExc_ValueError, "_kernel.time_payload: bad sizes");
        return NULL;
    }
    harp_robot_default(&r, (int)v[0], (int)K);
    r.link_length = v[1]; r.tendon_radius = v[2]; r.channel_length = v[3]; r.contact_radius = v[4];
    r.ring_radius = v[5]; r.friction = v[6]; r.link_mass = v[7]; r.tendon_friction = v[8];
    r.com[0] = v[9]; r.com[1] = v[10]; r.com[2] = v[11];
    for (Py_ssize_t k = 0; k < K; k++) {
        PyObject *x = PySequence_GetItem(oang, k);
        r.tendon_angles[k] = x ? PyFloat_AsDouble(x) : NAN;
        Py_XDECREF(x);
    }
    if (PyErr_Occurred()) return NULL;
    harp_load_default(&l);
    int n = r.links;
    if (n < 1 || n > HARP_MAX_LINKS) {
        PyErr_SetString(PyExc_ValueError, "_kernel.time_payload: bad links");
        return NULL;
    }
    Buf b[4];
    memset(b, 0, sizeof b);
    Py_ssize_t sizes[4] = {B * n, B * n, B * K, B * 3};
    const char *names[4] = {"phi", "theta", "T", "u"};
    for (int k = 0; k < 4; k++)
        if (get(o[k], &b[k], sizes[k], "d", 0, names[k]) < 0) { release(b, 4); return NULL; }
    double *per = PyMem_Malloc(sizeof(double) * (size_t)n), best = INFINITY, sum = 0.0;
    int rc = 0;
    if (!per) { release(b, 4); return PyErr_NoMemory(); }
    Py_BEGIN_ALLOW_THREADS
    for (int it = 0; it < repeat && rc == 0; it++) {
        double t0 = now();
        sum = 0.0;
        for (Py_ssize_t s = 0; s < B && rc == 0; s++) {
            harp_result out;
            out.per_link = per;
            out.tendon_tensions = NULL;
            memcpy(l.direction, D(b[3]) + 3 * s, 3 * sizeof(double));
            rc = harp_payload(&r, &l, D(b[0]) + s * n, D(b[1]) + s * n, D(b[2]) + s * K, &out);
            sum += out.payload;
        }
        double dt = now() - t0;
        if (dt < best) best = dt;
    }
    Py_END_ALLOW_THREADS
    PyMem_Free(per);
    release(b, 4);
    if (rc) {
        PyErr_Format(PyExc_ValueError, "_kernel.time_payload: %s", harp_strerror(rc));
        return NULL;
    }
    return Py_BuildValue("dd", best, sum);
}

static const char strerror_doc[] = "strerror(code) -> harp_strerror(code)";

static PyObject *py_strerror(PyObject *self, PyObject *arg)
{
    (void)self;
    long code = PyLong_AsLong(arg);
    if (code == -1 && PyErr_Occurred()) return NULL;
    return PyUnicode_FromString(harp_strerror((int)code));
}

static const char joints_doc[] =
    "joints(m, load_cap, F0, F1, M0, M1, axis, reference, mu, ro, rc, payload, flags)\n"
    "Payloads of m joints from their wrenches (arrays (m, 3); reference, mu, ro, rc (m,)).";

static PyObject *joints(PyObject *self, PyObject *args)
{
    (void)self;
    Py_ssize_t m;
    double load_cap;
    PyObject *o[11];
    if (!PyArg_ParseTuple(args, "ndOOOOOOOOOOO", &m, &load_cap, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5],
                          &o[6], &o[7], &o[8], &o[9], &o[10]))
        return NULL;
    Buf b[11];
    memset(b, 0, sizeof b);
    const char *names[11] = {"F0", "F1", "M0", "M1", "axis", "reference", "mu", "ro", "rc", "payload", "flags"};
    for (int k = 0; k < 11; k++) {
        Py_ssize_t size = k < 5 ? 3 * m : m;
        if (get(o[k], &b[k], size, k == 10 ? "B" : "d", k >= 9, names[k]) < 0) { release(b, 11); return NULL; }
    }
    unsigned char *flags = (unsigned char *)b[10].view.buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < m; i++) {
        Joint j = {D(b[0]) + 3 * i, D(b[1]) + 3 * i, D(b[2]) + 3 * i, D(b[3]) + 3 * i, D(b[4]) + 3 * i,
                   D(b[5])[i], D(b[6])[i], D(b[7])[i], D(b[8])[i]};
        double fs, *pay = D(b[9]) + i;
        *pay = NAN;
        flags[i] = (unsigned char)joint_payload(&j, load_cap, pay, &fs);
        if (flags[i] & FLAG_NUMPY) *pay = NAN;
    }
    Py_END_ALLOW_THREADS
    release(b, 11);
    Py_RETURN_NONE;
}

static const char polynomials_doc[] =
    "polynomials(m, load_cap, F0, F1, M0, M1, axis, reference, mu, ro, rc, out)\n"
    "The kernel's scales and margin polynomials of m joints, 33 numbers each (for the tests):\n"
    "scale, load, cap, FF[3], MM[3], FM[3], force[5], tpos[3], tneg[3], Fe[2], Me[2], X[3], near[3].";

static PyObject *polynomials(PyObject *self, PyObject *args)
{
    (void)self;
    Py_ssize_t m;
    double load_cap;
    PyObject *o[10];
    if (!PyArg_ParseTuple(args, "ndOOOOOOOOOO", &m, &load_cap, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5],
                          &o[6], &o[7], &o[8], &o[9]))
        return NULL;
    Buf b[10];
    memset(b, 0, sizeof b);
    const char *names[10] = {"F0", "F1", "M0", "M1", "axis", "reference", "mu", "ro", "rc", "out"};
    for (int k = 0; k < 10; k++) {
        Py_ssize_t size = k < 5 ? 3 * m : (k == 9 ? NPOLY * m : m);
        if (get(o[k], &b[k], size, "d", k == 9, names[k]) < 0) { release(b, 10); return NULL; }
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        Joint j = {D(b[0]) + 3 * i, D(b[1]) + 3 * i, D(b[2]) + 3 * i, D(b[3]) + 3 * i, D(b[4]) + 3 * i,
                   D(b[5])[i], D(b[6])[i], D(b[7])[i], D(b[8])[i]};
        Poly P;
        build_poly(&j, load_cap, &P);
        double *out = D(b[9]) + NPOLY * i;
        double parts[NPOLY] = {P.scale, P.load, P.cap};
        int k = 3;
        const double *src[] = {P.FF, P.MM, P.FM, P.force, P.tpos, P.tneg, P.Fe, P.Me, P.X, P.near};
        int len[] = {3, 3, 3, 5, 3, 3, 2, 2, 3, 3};
        for (int a = 0; a < 10; a++)
            for (int c = 0; c < len[a]; c++) parts[k++] = src[a][c];
        memcpy(out, parts, sizeof parts);
    }
    release(b, 10);
    Py_RETURN_NONE;
}

/* -- the core's scalar rates, for the benchmark's bound (README "Performance") ------------- */

static const char rates_doc[] =
    "rates(n) -> (flops, sqrts, divisions, sincos pairs) per second, scalar, on this core:\n"
    "12 independent multiply-add chains; independent square roots, divisions, sin+cos pairs (the\n"
    "library's sincos_one, as the kinematics computes them).";

#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-vectorize", "no-tree-slp-vectorize")))   /* scalar: the bound is */
#endif
static PyObject *rates(PyObject *self, PyObject *args)
{
    (void)self;
    long n;
    if (!PyArg_ParseTuple(args, "l", &n)) return NULL;
    volatile double seed = 1.0000001, sink;
    double a = seed, b = 1e-9 * seed, x[12], t0, out[4];
    for (int k = 0; k < 12; k++) x[k] = seed + k;
    Py_BEGIN_ALLOW_THREADS
    t0 = now();
    for (long i = 0; i < n; i++)
        for (int k = 0; k < 12; k++) x[k] = x[k] * a + b;           /* 2 flops each */
    out[0] = 24.0 * n / (now() - t0);
    double acc[4] = {0, 0, 0, 0}, y = seed;
    t0 = now();
    for (long i = 0; i < n; i++, y += 1.0)
        for (int k = 0; k < 4; k++) acc[k] += sqrt(y + k);
    out[1] = 4.0 * n / (now() - t0);
    t0 = now();
    for (long i = 0; i < n; i++, y += 1.0)
        for (int k = 0; k < 4; k++) acc[k] += a / (y + k);
    out[2] = 4.0 * n / (now() - t0);
    long m = n / 4 > 0 ? n / 4 : 1;
    t0 = now();
    for (long i = 0; i < m; i++, y += 0.1) {           /* the library's own, one at a time */
        double sn, cs;
        sincos_one(y, &sn, &cs);
        acc[i & 3] += sn + cs;
    }
    out[3] = (double)m / (now() - t0);
    double all = acc[0] + acc[1] + acc[2] + acc[3];
    for (int k = 0; k < 12; k++) all += x[k];                    /* every chain is live */
    sink = all;
    (void)sink;
    Py_END_ALLOW_THREADS
    return Py_BuildValue("dddd", out[0], out[1], out[2], out[3]);
}

static PyMethodDef methods[] = {
    {"rates", rates, METH_VARARGS, rates_doc},
    {"snakes", snakes, METH_VARARGS, snakes_doc},
    {"one", one, METH_VARARGS, one_doc},
    {"payload1", payload1, METH_VARARGS, payload1_doc},
    {"time_payload", time_payload, METH_VARARGS, time_payload_doc},
    {"strerror", py_strerror, METH_O, strerror_doc},
    {"joints", joints, METH_VARARGS, joints_doc},
    {"polynomials", polynomials, METH_VARARGS, polynomials_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_kernel",
                                    "The compiled closed-form kernel of harp_nlp (see _kernel.c).", -1, methods};

PyMODINIT_FUNC PyInit__kernel(void)
{
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    PyModule_AddIntConstant(m, "FLAG_NUMPY", FLAG_NUMPY);
    PyModule_AddIntConstant(m, "FLAG_HOLDS", FLAG_HOLDS);
    PyModule_AddIntConstant(m, "NWRENCH", NWRENCH);
    PyModule_AddIntConstant(m, "NPOLY", NPOLY);
    PyModule_AddIntConstant(m, "ROBOT_FIXED", ROBOT_FIXED);
    PyModule_AddIntConstant(m, "CTX_FIXED", CTX_FIXED);
#ifdef KERNEL_SOURCE_SHA256
    PyModule_AddStringConstant(m, "SOURCE_SHA256", KERNEL_SOURCE_SHA256);
#endif
    return m;
}

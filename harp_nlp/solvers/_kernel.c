/* The closed-form payload, compiled: a CPython extension on the buffer protocol only.
 *
 * The same mathematics as harp_nlp/solvers/closed_form.py (the numpy code, which is the
 * statement of record and the fallback) and harp_nlp/model/wrench.py, one joint at a time:
 *
 *   kinematics and joint wrench (eqs. 1-11, docs/model.md §2-3)   -> F0, F1, M0, M1, frame
 *   scale-free units f_s, f_L and the margin polynomials            (Polynomials)
 *   force-slip quartic by Ferrari's method in real arithmetic, polished by Newton steps,
 *   torsion and F.M quadratics, the smallest transmitted force       (Polynomials.candidates)
 *   the exact interval test                                          (_first_failure)
 *   holds unloaded, by the contact state                             (contact.holds)
 *   the binding constraint at the payload                            (contact.binding_constraint)
 *
 * A joint the kernel does not finish is *flagged* (FLAG_NUMPY) and left to the numpy code:
 * a degenerate quartic (leading coefficient < 1e-2 of the largest: widely spread roots, the
 * companion matrix's job), a resolvent with no usable positive root (a biquadratic), a
 * possible contact at the socket's rim (the octic), a narrow first failing interval
 * (clustered roots, bisected on the exact test), or anything not finite. tests/test_kernel.py
 * pins kernel and numpy together: wrenches, polynomial coefficients, payloads.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#define FLAG_NUMPY 1        /* payload not computed here: the numpy code decides */
#define FLAG_HOLDS 2        /* the joint holds unloaded */
#define RELATIVE_FLOOR 1e-12
#define BINDING_TOL 1e-6
#define NPOLY 33            /* doubles per joint written by polynomials() */
#define NWRENCH 22          /* F0 F1 M0 M1 (3 each), frame (9, row-major), reference */

enum { FORCE_SLIP = 0, TORSION_SLIP = 1, LIFT_OFF = 2, NO_BINDING = -1 };

/* np.maximum: NaN propagates (C's fmax drops it, and is a library call without -ffast-math) */
static inline double maxp(double a, double b) { return (a > b || a != a) ? a : b; }
static inline double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline double norm3(const double *a) { return sqrt(dot3(a, a)); }
static inline void cross3(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* -- one joint's data ------------------------------------------------------------------ */
typedef struct {
    const double *F0, *F1, *M0, *M1, *e;   /* e: socket axis, x of link i-1's frame */
    double reference, mu, ro, rc;
} Joint;

typedef struct {
    double scale, load, cap, lever;        /* f_s, f_L (N per unit t), load cap in t, f_s / f_L */
    double FF[3], MM[3], FM[3], force[5], tpos[3], tneg[3], Fe[2], Me[2], X[3], near[3];
    double mu, kappa, F0F1, F1F1;
} Poly;

static inline void quad(const double *a0, const double *a1, const double *b0, const double *b1, double *o)
{
    o[0] = dot3(a0, b0);
    o[1] = dot3(a0, b1) + dot3(a1, b0);
    o[2] = dot3(a1, b1);
}

static inline void pmul2(const double *a, const double *b, double *o)   /* (2) x (2) -> (3) */
{
    o[0] = a[0] * b[0];
    o[1] = a[0] * b[1] + a[1] * b[0];
    o[2] = a[1] * b[1];
}

static inline void pmul3(const double *a, const double *b, double *o)   /* (3) x (3) -> (5) */
{
    o[0] = a[0] * b[0];
    o[1] = a[0] * b[1] + a[1] * b[0];
    o[2] = a[0] * b[2] + a[1] * b[1] + a[2] * b[0];
    o[3] = a[1] * b[2] + a[2] * b[1];
    o[4] = a[2] * b[2];
}

static inline double pval(const double *c, int n, double t)   /* Horner, ascending, n coefficients */
{
    double out = 0.0;
    for (int k = n - 1; k >= 0; k--) out = out * t + c[k];
    return out;
}

static inline double force_poly(double mu, double FF, double MM, double FM)
{
    double m2 = mu * mu;
    return m2 * (FF * FF) - (1 + m2) * (MM * FF) + (1 + m2) * (1 + m2) * (FM * FM);
}

static void build_poly(const Joint *j, double load_cap, Poly *P)
{
    double ro = j->ro;
    double own = maxp(norm3(j->F0), norm3(j->M0) / ro);
    double f = maxp(own, RELATIVE_FLOOR * j->reference);
    if (!(f > 0)) f = 1.0;
    double lever = maxp(norm3(j->F1), norm3(j->M1) / ro);
    P->scale = f;
    P->lever = lever;
    P->load = f / lever;
    P->cap = load_cap * lever;
    double g = 1.0 / lever, fro = f * ro;
    double F0[3], F1[3], M0[3], M1[3], c[3];
    for (int k = 0; k < 3; k++) {
        F0[k] = j->F0[k] / f;
        F1[k] = j->F1[k] * g;
        M0[k] = j->M0[k] / fro;
        M1[k] = j->M1[k] * g / ro;
    }
    quad(F0, F1, F0, F1, P->FF);
    quad(M0, M1, M0, M1, P->MM);
    quad(F0, F1, M0, M1, P->FM);
    double mu = j->mu, mum = (j->mu * j->rc) / ro, m2 = mu * mu;
    P->mu = mu;
    double a[5], b[5], d[5];
    pmul3(P->FF, P->FF, a);
    pmul3(P->MM, P->FF, b);
    pmul3(P->FM, P->FM, d);
    for (int k = 0; k < 5; k++) P->force[k] = m2 * a[k] - (1 + m2) * b[k] + (1 + m2) * (1 + m2) * d[k];
    P->kappa = mum - 1.0 / mum;
    for (int k = 0; k < 3; k++) {
        P->tpos[k] = P->FF[k] - P->MM[k] + P->kappa * P->FM[k];
        P->tneg[k] = P->FF[k] - P->MM[k] - P->kappa * P->FM[k];
    }
    P->F0F1 = dot3(F0, F1);
    P->F1F1 = dot3(F1, F1);
    const double *e = j->e;
    P->Fe[0] = dot3(F0, e); P->Fe[1] = dot3(F1, e);
    P->Me[0] = dot3(M0, e); P->Me[1] = dot3(M1, e);
    double c1[3], c2[3];
    cross3(M0, F0, c); P->X[0] = dot3(c, e);
    cross3(M0, F1, c1); cross3(M1, F0, c2);
    for (int k = 0; k < 3; k++) c[k] = c1[k] + c2[k];
    P->X[1] = dot3(c, e);
    cross3(M1, F1, c); P->X[2] = dot3(c, e);
    double fe2[3];
    pmul2(P->Fe, P->Fe, fe2);
    for (int k = 0; k < 3; k++) P->near[k] = m2 * P->FF[k] - (1 + m2) * fe2[k];
}

/* F_N^2 without cancellation (contact.normal_force_squared); D its discriminant's root */
static inline double normal_force_squared(double FF, double MM, double FM, double ro2, double *Dout)
{
    double b = MM - ro2 * FF;
    double D = sqrt(b * b + 4 * ro2 * (FM * FM));
    if (Dout) *Dout = D;
    if (b >= 0) return D > 0 ? 2 * (FM * FM) / (b + D) : 0.0;
    return (D - b) / (2 * ro2);
}

static inline double clip(double x, double lo, double hi)    /* np.clip: NaN stays NaN */
{
    x = x < lo ? lo : x;
    return x > hi ? hi : x;
}

/* Polynomials.holds at one scaled load t */
static int poly_holds(const Poly *P, double t)
{
    double FF = pval(P->FF, 3, t), MM = pval(P->MM, 3, t), FM = pval(P->FM, 3, t);
    double Fe = pval(P->Fe, 2, t), Me = pval(P->Me, 2, t), X = pval(P->X, 3, t);
    double v = clip(normal_force_squared(FF, MM, FM, 1.0, NULL), 0.0, FF);
    int force = force_poly(P->mu, FF, MM, FM) >= 0;
    int torsion = FF - MM + P->kappa * fabs(FM) >= 0;
    int lift = -v * Fe - sqrt(v) * X - FM * Me > 0;
    return force && torsion && lift && v > 0;
}

/* -- the contact state and its margins (contact.contact_state, slip_margins) ---------- */
typedef struct { double FN, Ff, Mt, n[3]; } State;

static void contact_state(const double *F, const double *M, double ro, const double *axis, State *s)
{
    double FF = dot3(F, F), MM = dot3(M, M), FM = dot3(F, M), FxM[3], D;
    cross3(F, M, FxM);
    double v = normal_force_squared(FF, MM, FM, ro * ro, &D);
    double w = (D + MM + ro * ro * FF > 0) ? 2 * dot3(FxM, FxM) / (MM + ro * ro * FF + D) : 0.0;
    double FN = sqrt(clip(v, 0.0, FF)), Ff = sqrt(clip(w, 0.0, FF));
    double Mt = FN > 0 ? FM / FN : sqrt(maxp(MM - ro * ro * (Ff * Ff), 0.0));
    double sN = -FN, c = -Mt, MxF[3], n[3];
    cross3(M, F, MxF);
    double den = ro * FF + c * c / ro;
    for (int k = 0; k < 3; k++) {
        double num = (ro * sN) * F[k] - MxF[k] + (c / ro) * M[k];
        n[k] = den > 0 ? num / den : axis[k];
    }
    double nn = norm3(n);
    for (int k = 0; k < 3; k++) s->n[k] = n[k] / nn;
    s->FN = FN; s->Ff = Ff; s->Mt = Mt;
}

static void margins(const Joint *j, double load, double *force, double *torsion, double *lift, double *FN)
{
    double F[3], M[3];
    State s;
    for (int k = 0; k < 3; k++) {
        F[k] = j->F0[k] + load * j->F1[k];
        M[k] = j->M0[k] + load * j->M1[k];
    }
    contact_state(F, M, j->ro, j->e, &s);
    *force = j->mu * s.FN - s.Ff;
    *torsion = j->mu * s.FN - fabs(s.Mt) / j->rc;
    *lift = dot3(s.n, j->e);
    if (FN) *FN = s.FN;
}

static int holds_at(const Joint *j, double load)
{
    double f, t, l;
    margins(j, load, &f, &t, &l, NULL);
    return f >= 0 && t >= 0 && l > 0;
}

static int binding_at(const Joint *j, double load, double scale)
{
    double f, t, l, FN;
    margins(j, load, &f, &t, &l, &FN);
    if (FN <= BINDING_TOL * scale || l <= BINDING_TOL) return LIFT_OFF;
    return f <= t ? FORCE_SLIP : TORSION_SLIP;
}

/* -- roots -------------------------------------------------------------------------------- */
/* _quadratic_roots: real roots of c0 + c1 t + c2 t^2, NaN where none */
static void quadratic_roots(const double *c, double *r)
{
    double c0 = c[0], c1 = c[1], c2 = c[2];
    double disc = c1 * c1 - 4 * c0 * c2;
    int linear = fabs(c2) <= 1e-14 * (fabs(c0) + fabs(c1));
    if (linear) {
        r[0] = -c0 / c1;
        r[1] = NAN;
        return;
    }
    if (!(disc >= 0)) {
        r[0] = r[1] = NAN;
        return;
    }
    double q = -0.5 * (c1 + copysign(sqrt(disc), c1));
    r[0] = q / c2;
    r[1] = c0 / q;
}

/* The largest real root of m^3 + A m^2 + B m + C (Cardano / trigonometric), polished */
static double cubic_largest(double A, double B, double C)
{
    double P = B - A * A / 3, Q = 2 * A * A * A / 27 - A * B / 3 + C;
    double disc = Q * Q / 4 + P * P * P / 27, m;
    if (disc > 0) {
        double h = -Q / 2, u3 = h + copysign(sqrt(disc), h), u = cbrt(u3);
        m = (u != 0 ? u - P / (3 * u) : 0.0) - A / 3;
    } else if (P < 0) {
        double rr = sqrt(-P / 3), arg = clip((-Q / 2) / (rr * rr * rr), -1.0, 1.0);
        m = 2 * rr * cos(acos(arg) / 3) - A / 3;
    } else {
        m = -A / 3;
    }
    for (int k = 0; k < 2; k++) {
        double f = ((m + A) * m + B) * m + C, df = (3 * m + 2 * A) * m + B;
        if (df != 0) {
            double step = f / df;
            if (fabs(step) < 0.1 * (1 + fabs(m))) m -= step;
        }
    }
    return m;
}

/* _quartic_roots by Ferrari's method in real arithmetic: 4 roots, NaN where complex (a complex
 * pair with |Im| <= 1e-4 (1 + |Re|) counts as real, as in the numpy code). Returns 0, or 1
 * where the numpy code must decide (degenerate quartic, biquadratic, not finite). */
static int quartic_roots(const double *c_in, double *z)
{
    double scale = 0, c[5];
    for (int k = 0; k < 5; k++) scale = maxp(scale, fabs(c_in[k]));
    if (!(scale > 0) || !isfinite(scale)) return 1;
    for (int k = 0; k < 5; k++) c[k] = c_in[k] / scale;
    if (!(fabs(c[4]) >= 1e-2) || !(fabs(c[0]) >= 1e-8)) return 1;   /* widely spread roots */
    double a = c[3] / c[4], b = c[2] / c[4], cc = c[1] / c[4], d = c[0] / c[4];
    double p = b - 3 * a * a / 8, q = cc - a * b / 2 + a * a * a / 8;
    double r = d - a * cc / 4 + a * a * b / 16 - 3 * a * a * a * a / 256;
    double m = cubic_largest(p, p * p / 4 - r, -(q * q) / 8);
    if (!(m > 0)) return 1;
    double s = sqrt(2 * m);
    if (!(s >= 1e-12)) return 1;                               /* biquadratic */
    double D[2] = {-2 * p - 2 * m - 2 * q / s, -2 * p - 2 * m + 2 * q / s}, sign[2] = {1, -1};
    for (int h = 0; h < 2; h++) {
        double centre = sign[h] * s / 2 - a / 4;
        if (D[h] >= 0) {
            double w = sqrt(D[h]) / 2;
            z[2 * h] = centre + w;
            z[2 * h + 1] = centre - w;
        } else {
            double im = sqrt(-D[h]) / 2;
            z[2 * h] = z[2 * h + 1] = (im <= 1e-4 * (1.0 + fabs(centre))) ? centre : NAN;
        }
    }
    for (int k = 0; k < 4; k++)
        if (isinf(z[k])) return 1;
    return 0;
}

/* _newton: 3 Newton steps on the force quartic, its value from the quadratics; *slow is set
 * where the next step would exceed CONVERGED of the root (Polynomials.force_roots) */
#define CONVERGED 1e-9
static void polish(const Poly *P, double *t, int *slow)     /* the 4 roots t in lockstep */
{
    const double *c = P->force;
    double dc[4] = {c[1], 2 * c[2], 3 * c[3], 4 * c[4]};
    for (int k = 0; k <= 3; k++) {
        for (int r = 0; r < 4; r++) {
            double x = t[r];
            if (x != x) continue;                         /* no root: stays NaN */
            double f = force_poly(P->mu, pval(P->FF, 3, x), pval(P->MM, 3, x), pval(P->FM, 3, x));
            double df = pval(dc, 4, x), step = df != 0 ? f / df : 0.0;
            if (k == 3) {
                if (fabs(step) > CONVERGED * fabs(x)) *slow = 1;
            } else if (fabs(step) < 0.1 * (1 + fabs(x))) {
                t[r] = x - step;
            }
        }
    }
}

static int may_reach_rim(const Poly *P, double t)
{
    const double *c = P->near;
    if (!isfinite(t)) t = 0.0;
    double vertex = c[2] < 0 ? clip(-c[1] / (2 * c[2]), 0.0, t) : 0.0;
    double a = pval(c, 3, 0.0), b = pval(c, 3, t), v = pval(c, 3, vertex);
    if (isnan(a) || isnan(b) || isnan(v)) return 1;
    return maxp(a, maxp(b, v)) >= 0;
}

/* -- contact at the socket's rim: the octic R (Polynomials.rim) ------------------------------ */
static void pmul(const double *a, int na, const double *b, int nb, double *o)   /* na, nb: lengths */
{
    for (int k = 0; k < na + nb - 1; k++) o[k] = 0.0;
    for (int k = 0; k < na; k++)
        for (int i = 0; i < nb; i++) o[k + i] += a[k] * b[i];
}

static void rim_poly(const Poly *P, double *R)        /* R, 9 coefficients, as numpy's _rim */
{
    double FeFe[3], MeMe[3], S[3], XX[5], MmF[3], t4a[5], FeFM[4], t4b[5], B[5], FMFM[5], SS[5], MS[5];
    double a8[9], b8[9], c8[9];
    pmul(P->Fe, 2, P->Fe, 2, FeFe);
    pmul(P->Me, 2, P->Me, 2, MeMe);
    for (int k = 0; k < 3; k++) { S[k] = FeFe[k] + MeMe[k]; MmF[k] = P->MM[k] - P->FF[k]; }
    pmul(P->X, 3, P->X, 3, XX);
    pmul(FeFe, 3, MmF, 3, t4a);
    pmul(P->Fe, 2, P->FM, 3, FeFM);
    pmul(FeFM, 4, P->Me, 2, t4b);
    for (int k = 0; k < 5; k++) B[k] = XX[k] + t4a[k] - 2 * t4b[k];
    pmul(P->FM, 3, P->FM, 3, FMFM);
    pmul(S, 3, S, 3, SS);
    pmul(FMFM, 5, SS, 5, a8);
    pmul(MmF, 3, S, 3, MS);
    pmul(MS, 5, B, 5, b8);
    pmul(B, 5, B, 5, c8);
    for (int k = 0; k < 9; k++) R[k] = a8[k] + b8[k] - c8[k];
}

static double rim_value(const Poly *P, double t)       /* R at t from its pieces (Polynomials.rim(t)) */
{
    double FF = pval(P->FF, 3, t), MM = pval(P->MM, 3, t), FM = pval(P->FM, 3, t);
    double Fe = pval(P->Fe, 2, t), Me = pval(P->Me, 2, t), X = pval(P->X, 3, t);
    double S = Fe * Fe + Me * Me, B = X * X + (Fe * Fe) * (MM - FF) - 2 * ((Fe * FM) * Me);
    return (FM * FM) * (S * S) + ((MM - FF) * S) * B - B * B;
}

/* A root of c (n coefficients) in [a, b] where f(a), f(b) have opposite signs: Illinois. */
static double bracketed(const double *c, int n, double a, double b, double fa, double fb)
{
    int side = 0;
    for (int it = 0; it < 200 && b - a > 4e-16 * (fabs(a) > fabs(b) ? fabs(a) : fabs(b)); it++) {
        double x = (a * fb - b * fa) / (fb - fa);
        if (!(x > a && x < b)) x = 0.5 * (a + b);
        double fx = pval(c, n, x);
        if (fx == 0) return x;
        if ((fx > 0) == (fa > 0)) {
            a = x; fa = fx;
            if (side == -1) fb *= 0.5;
            side = -1;
        } else {
            b = x; fb = fx;
            if (side == 1) fa *= 0.5;
            side = 1;
        }
    }
    return 0.5 * (a + b);
}

/* Every real root of c (degree d <= 8, ascending) in [a, b], sorted, into out; the roots of
 * its derivative (the critical points) separate them, found the same way, recursively. */
static int real_roots(const double *c, int d, double a, double b, double *out, double *crit, int *ncrit)
{
    double dc[8], cr[8], inner[8];
    int m = 0, count = 0, dummy;
    while (d > 0 && c[d] == 0) d--;
    if (d == 0) { *ncrit = 0; return 0; }
    for (int k = 1; k <= d; k++) dc[k - 1] = k * c[k];
    if (d > 1) m = real_roots(dc, d - 1, a, b, cr, inner, &dummy);
    double lo = a, flo = pval(c, d + 1, a);
    for (int i = 0; i <= m; i++) {
        double hi = i < m ? cr[i] : b, fhi = pval(c, d + 1, hi);
        if (flo == 0) { if (count == 0 || out[count - 1] != lo) out[count++] = lo; }
        else if ((flo < 0) != (fhi < 0) && fhi != 0) out[count++] = bracketed(c, d + 1, lo, hi, flo, fhi);
        lo = hi; flo = fhi;
    }
    if (flo == 0 && (count == 0 || out[count - 1] != lo)) out[count++] = lo;
    for (int i = 0; i < m; i++) crit[i] = cr[i];
    *ncrit = m;
    return count;
}

/* Newton steps on R with its value from the pieces (_polish(R, roots, sub.rim)) */
static double polish_rim(const Poly *P, const double *R, double t)
{
    double dR[8];
    for (int k = 1; k < 9; k++) dR[k - 1] = k * R[k];
    for (int k = 0; k < 3; k++) {
        double f = rim_value(P, t), df = pval(dR, 8, t), step = df != 0 ? f / df : 0.0;
        if (fabs(step) < 0.1 * (1 + fabs(t))) t -= step;
    }
    return t;
}

static inline double sgn(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : (x == 0 ? 0.0 : NAN)); }

/* _sign_change: r moved to the nearest sign change of R's pieces within 1e-2 of it */
static double sign_change(const Poly *P, double r)
{
    if (!(r > 0) || !isfinite(r)) return r;
    double f0 = sgn(rim_value(P, r)), inner = 0.0, step = 1e-13, a = r, b = r;
    if (f0 == 0 || f0 != f0) return r;
    int found = 0;
    while (!found && step <= 1e-2) {
        for (int side = -1; side <= 1 && !found; side += 2) {
            double x = r * (1 + side * step);
            if (sgn(rim_value(P, x)) != f0) {
                double y = r * (1 + side * inner);
                a = x < y ? x : y;
                b = x < y ? y : x;
                found = 1;
            }
        }
        inner = step;
        step *= 2;
    }
    if (!found || !(a < b)) return r;
    double fa = sgn(rim_value(P, a));
    for (int k = 0; k < 60; k++) {
        double m = 0.5 * (a + b);
        if (sgn(rim_value(P, m)) == fa) a = m; else b = m;
    }
    return a;
}

static void sort(double *c, int n)                     /* insertion sort */
{
    for (int k = 1; k < n; k++) {
        double x = c[k];
        int i = k - 1;
        while (i >= 0 && c[i] > x) { c[i + 1] = c[i]; i--; }
        c[i + 1] = x;
    }
}

/* _first_failure: [t, hi] of the first failing interval between sorted candidates */
static void first_failure(const Poly *P, const double *cand, int n, double *t, double *hi)
{
    double lo = 0.0;
    *t = *hi = INFINITY;
    for (int k = 0; k < n; k++) {
        if (lo < cand[k] && !poly_holds(P, 0.5 * (lo + cand[k]))) {
            *t = lo;
            *hi = cand[k];
            return;
        }
        lo = cand[k];
    }
}

/* -- one joint: payload (N), flags ---------------------------------------------------------- */
static int joint_payload(const Joint *j, double load_cap, double *payload, double *fs)
{
    Poly P;
    build_poly(j, load_cap, &P);
    *fs = P.scale;
    if (!holds_at(j, 0.0)) {                               /* slips unloaded: payload 0 */
        *payload = 0.0;
        return isfinite(P.scale) ? 0 : FLAG_NUMPY;
    }
    double cand[12 + 8 + 7], cap = P.cap, old[5], scale = 1.0;
    for (int k = 0; k < 5; k++, scale *= P.lever) old[k] = P.force[k] * scale;   /* in t / lever */
    if (!isfinite(P.load) || !isfinite(cap) || quartic_roots(old, cand)) return FLAG_NUMPY;
    int slow = 0;
    for (int k = 0; k < 4; k++) cand[k] *= P.lever;
    polish(&P, cand, &slow);
    if (slow) return FLAG_NUMPY;
    quadratic_roots(P.tpos, cand + 4);
    quadratic_roots(P.tneg, cand + 6);
    quadratic_roots(P.FM, cand + 8);
    cand[10] = -P.F0F1 / P.F1F1;
    cand[11] = cap;
    for (int k = 0; k < 12; k++) {
        double x = cand[k];
        cand[k] = (x > 0 && x <= cap) ? x : cap;
    }
    sort(cand, 12);
    double t, hi;
    first_failure(&P, cand, 12, &t, &hi);
    double reach = hi < cap ? hi : cap;
    if (may_reach_rim(&P, reach)) {                        /* add the rim crossings up to there */
        double R[9], crit[8];
        int ncrit, n = 12;
        rim_poly(&P, R);
        for (int k = 0; k < 9; k++)
            if (!isfinite(R[k])) return FLAG_NUMPY;
        int m = real_roots(R, 8, 0.0, reach, cand + 12, crit, &ncrit);
        for (int k = 0; k < m; k++) {
            double x = sign_change(&P, polish_rim(&P, R, cand[12 + k]));
            cand[n++] = (x > 0 && x <= cap) ? x : cap;
        }
        for (int k = 0; k < ncrit; k++) {                  /* touching roots: harmless extras */
            double x = sign_change(&P, crit[k]);
            if (x > 0 && x <= cap) cand[n++] = x;
        }
        sort(cand, n);
        double hi_rim;
        first_failure(&P, cand, n, &t, &hi_rim);
        /* the octic can lose most digits (a nearly axial pull): keep the answer only where the
         * exact test holds just below it and fails just above, else the numpy code decides */
        if (isfinite(t) && !(holds_at(j, t * (1 - 1e-9) * P.load) && !holds_at(j, t * (1 + 1e-9) * P.load)))
            return FLAG_NUMPY;
    }
    if (isfinite(t) && hi - t <= 1e-6 * maxp(t, 1e-3)) return FLAG_NUMPY;
    *payload = t * P.load;
    return FLAG_HOLDS;
}

/* -- kinematics and wrenches of one snake (kinematics.link_frames, wrench.joint_wrenches) --- */
/* robot row: L, r, d, ro, rc, mu, mass, com[3], cos a[K], sin a[K] */
#define ROBOT_FIXED 10

static void snake_wrenches(int n, int K, const double *phi, const double *theta, const double *T,
                           const double *u, const double *g, const double *point, const double *rob,
                           double *R, double *O, double *S, double *W)
{
    double L = rob[0], r = rob[1], d = rob[2], ro = rob[3], mass = rob[6];
    const double *com = rob + 7, *ca = rob + ROBOT_FIXED, *sa = rob + ROBOT_FIXED + K;
    memset(R, 0, 9 * sizeof(double));
    R[0] = R[4] = R[8] = 1.0;
    O[0] = O[1] = O[2] = 0.0;
    for (int i = 1; i <= n; i++) {                          /* R_i = R_{i-1} Rx(th) Ry(ph) Rx(-th) */
        double cp = cos(phi[i - 1]), sp = sin(phi[i - 1]), c = cos(theta[i - 1]), s = sin(theta[i - 1]);
        double rel[9] = {cp, -s * sp, c * sp,
                         s * sp, c * c + s * s * cp, c * s * (1 - cp),
                         -c * sp, c * s * (1 - cp), s * s + c * c * cp};
        const double *A = R + 9 * (i - 1);
        double *Ri = R + 9 * i;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                Ri[3 * a + b] = A[3 * a] * rel[b] + A[3 * a + 1] * rel[3 + b] + A[3 * a + 2] * rel[6 + b];
        for (int a = 0; a < 3; a++) O[3 * i + a] = O[3 * (i - 1) + a] + L * Ri[3 * a];
    }
    double P[3], weight[3];
    const double *Rn = R + 9 * n;
    for (int a = 0; a < 3; a++) {
        P[a] = O[3 * n + a] + (Rn[3 * a] * point[0] + Rn[3 * a + 1] * point[1] + Rn[3 * a + 2] * point[2]);
        weight[a] = mass * g[a];
    }
    /* S[i] = sum_{j >= i} com_j, com_j = O_j + R_j com (links j = 1..n) */
    double acc[3] = {0, 0, 0};
    for (int j = n; j >= 1; j--) {
        const double *Rj = R + 9 * j;
        for (int a = 0; a < 3; a++) {
            acc[a] += O[3 * j + a] + (Rj[3 * a] * com[0] + Rj[3 * a + 1] * com[1] + Rj[3 * a + 2] * com[2]);
            S[3 * j + a] = acc[a];
        }
    }
    double ref = 0.0;
    for (int i = 1; i <= n; i++) {
        double *w = W + NWRENCH * (i - 1), *F0 = w, *F1 = w + 3, *M0 = w + 6, *M1 = w + 9, *frame = w + 12;
        const double *Ri = R + 9 * i, *Rp = R + 9 * (i - 1), *Oi = O + 3 * i, *c = O + 3 * (i - 1);
        double F[3] = {0, 0, 0}, M[3] = {0, 0, 0};
        for (int k = 0; k < K; k++) {
            double p1 = r * ca[k], p2 = r * sa[k], A[3], Bx[3], seg[3], tau[3], arm[3], mo[3];
            for (int a = 0; a < 3; a++) {
                A[a] = Oi[a] + (Ri[3 * a] * 0.0 + Ri[3 * a + 1] * p1 + Ri[3 * a + 2] * p2);
                Bx[a] = c[a] + (Rp[3 * a] * d + Rp[3 * a + 1] * p1 + Rp[3 * a + 2] * p2);
                seg[a] = Bx[a] - A[a];
            }
            double len = norm3(seg);
            for (int a = 0; a < 3; a++) {
                tau[a] = T[k] * seg[a] / len;
                arm[a] = A[a] - c[a];
                F[a] += tau[a];
            }
            cross3(arm, tau, mo);
            for (int a = 0; a < 3; a++) M[a] += mo[a];
        }
        double count = (double)(n - i + 1), arm[3], mo[3], lever[3];
        for (int a = 0; a < 3; a++) {
            F0[a] = F[a] + count * weight[a];
            arm[a] = S[3 * i + a] - count * c[a];
            lever[a] = P[a] - c[a];
            F1[a] = u[a];
        }
        cross3(arm, weight, mo);
        for (int a = 0; a < 3; a++) M0[a] = M[a] + mo[a];
        cross3(lever, u, M1);
        memcpy(frame, Rp, 9 * sizeof(double));
        ref = maxp(ref, maxp(norm3(F0), norm3(M0) / ro));
    }
    for (int i = 0; i < n; i++) W[NWRENCH * i + 21] = ref;
}

static inline void joint_from_wrench(const double *w, const double *rob, Joint *j, double *e)
{
    e[0] = w[12]; e[1] = w[15]; e[2] = w[18];               /* frame[:, 0] */
    j->F0 = w; j->F1 = w + 3; j->M0 = w + 6; j->M1 = w + 9; j->e = e;
    j->reference = w[21]; j->ro = rob[3]; j->rc = rob[4]; j->mu = rob[5];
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
    "snakes(B, n, K, rows, load_cap, phi, theta, T, u, g, point, robot, payload, flags, binding, wrench)\n"
    "Payloads of B snakes of n joints and K tendons; robot has `rows` rows (1 or B) of 10 + 2K numbers;\n"
    "wrench (B, n, 22) receives the joint wrenches, or is None.";

static PyObject *snakes(PyObject *self, PyObject *args)
{
    (void)self;
    Py_ssize_t B, n, K, rows;
    double load_cap;
    PyObject *o[11];
    if (!PyArg_ParseTuple(args, "nnnndOOOOOOOOOOO", &B, &n, &K, &rows, &load_cap, &o[0], &o[1], &o[2],
                          &o[3], &o[4], &o[5], &o[6], &o[7], &o[8], &o[9], &o[10]))
        return NULL;
    if (B < 0 || n < 1 || K < 1 || (rows != 1 && rows != B)) {
        PyErr_SetString(PyExc_ValueError, "_kernel.snakes: bad sizes");
        return NULL;
    }
    Py_ssize_t RW = ROBOT_FIXED + 2 * K;
    Buf b[11];
    memset(b, 0, sizeof b);
    const char *names[11] = {"phi", "theta", "T", "u", "g", "point", "robot", "payload", "flags", "binding", "wrench"};
    Py_ssize_t sizes[11] = {B * n, B * n, B * K, B * 3, B * 3, B * 3, rows * RW, B * n, B * n, B, B * n * NWRENCH};
    const char *fmts[11] = {"d", "d", "d", "d", "d", "d", "d", "d", "B", "b", "d"};
    int keep = o[10] != Py_None;                             /* wrench=None: not returned */
    for (int k = 0; k < (keep ? 11 : 10); k++)
        if (get(o[k], &b[k], sizes[k], fmts[k], k >= 7, names[k]) < 0) { release(b, 11); return NULL; }
    double *scratch = PyMem_Malloc(sizeof(double) * ((size_t)(n + 1) * 15 + (keep ? 0 : (size_t)n * NWRENCH)));
    if (!scratch) { release(b, 11); return PyErr_NoMemory(); }
    double *R = scratch, *O = scratch + 9 * (n + 1), *S = scratch + 12 * (n + 1), *own = scratch + 15 * (n + 1);
    unsigned char *flags = (unsigned char *)b[8].view.buf;
    signed char *binding = (signed char *)b[9].view.buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t s = 0; s < B; s++) {
        const double *rob = D(b[6]) + (rows == 1 ? 0 : s * RW);
        double *W = keep ? D(b[10]) + s * n * NWRENCH : own, *pay = D(b[7]) + s * n, e[3], fs, best = INFINITY;
        unsigned char *fl = flags + s * n;
        snake_wrenches((int)n, (int)K, D(b[0]) + s * n, D(b[1]) + s * n, D(b[2]) + s * K, D(b[3]) + 3 * s,
                       D(b[4]) + 3 * s, D(b[5]) + 3 * s, rob, R, O, S, W);
        int flagged = 0, weakest = -1;
        double weakest_fs = 1.0;
        for (Py_ssize_t i = 0; i < n; i++) {
            Joint j;
            joint_from_wrench(W + NWRENCH * i, rob, &j, e);
            pay[i] = NAN;
            fl[i] = (unsigned char)joint_payload(&j, load_cap, &pay[i], &fs);
            if (fl[i] & FLAG_NUMPY) { flagged = 1; pay[i] = NAN; continue; }
            if (pay[i] < best) { best = pay[i]; weakest = (int)i; weakest_fs = fs; }
        }
        binding[s] = NO_BINDING;
        if (!flagged && weakest >= 0 && isfinite(best)) {
            Joint j;
            joint_from_wrench(W + NWRENCH * weakest, rob, &j, e);
            binding[s] = (signed char)binding_at(&j, best, weakest_fs);
        }
    }
    Py_END_ALLOW_THREADS
    PyMem_Free(scratch);
    release(b, 11);
    Py_RETURN_NONE;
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
#include <time.h>
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static const char rates_doc[] =
    "rates(n) -> (flops, sqrts, divisions, sincos pairs) per second, scalar, on this core:\n"
    "12 independent multiply-add chains; independent square roots, divisions, sin+cos pairs.";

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
    for (long i = 0; i < m; i++, y += 0.1) acc[i & 3] += sin(y) + cos(y);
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
#ifdef KERNEL_SOURCE_SHA256
    PyModule_AddStringConstant(m, "SOURCE_SHA256", KERNEL_SOURCE_SHA256);
#endif
    return m;
}

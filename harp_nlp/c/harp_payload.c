/* harp_payload.c: the closed-form payload of a HARP snake robot (see harp_payload.h).
 *
 * C99 and libm only. The same mathematics as harp_nlp/solvers/closed_form.py (the numpy code,
 * the statement of record), harp_nlp/model/wrench.py and kinematics.py, one joint at a time:
 *
 *   kinematics and joint wrench (eqs. 1-11, docs/model.md §2-3)    snake_core
 *   segment tensions with tendon friction (docs/model.md §8)       tendon_block, turn_angle
 *   scale-free units f_s, f_L and the margin polynomials             build_poly
 *   force-slip quartic by Ferrari's method in real arithmetic, polished by Newton steps;
 *   where Ferrari is not to be trusted (a degenerate quartic: widely spread roots, a
 *   biquadratic, an unconverged polish) the quartic's real roots on [0, cap] are bracketed
 *   between the roots of its derivatives and polished instead       force_candidates
 *   torsion and F.M quadratics, the smallest transmitted force        joint_payload
 *   the exact interval test                                           first_failure
 *   contact at the socket's rim: the octic's real roots, bracketed    rim_poly, real_roots
 *   a narrow first failing interval or an unconfirmed rim crossing:
 *   bisected on the exact test                                        bisect_exact
 *   the binding constraint at the payload                             binding_at
 *
 * snake_core does the first stages of 32 joints at a time in structure-of-arrays loops that
 * vectorise (an AVX2 clone where the CPU has it): the tendon wrenches, with tendon friction the
 * turns (atan2_pos), wraps and segment tensions too (tendon_block),
 * build_poly (build_poly_block), the unloaded test (holds_unloaded), Ferrari's quartic
 * (quartic_block) and the quadratics (quadratics_block), each bit for bit the one-joint code.
 *
 * harp_nlp/solvers/_kernel.c #includes this file (one C implementation); tests/test_clib.py
 * pins it to the numpy code per link, and the block loops to the one-joint code.
 */
#include "harp_payload.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#if defined(__FAST_MATH__)
#error "harp_payload.c needs IEEE arithmetic (its sin, cos and cube root round by it): compile without -ffast-math / -Ofast"
#endif
/* sincos_one and cbrt_harp round through doubles (the 1.5 2^52 trick, bit patterns): where the
 * compiler may keep wider intermediates (x87 without SSE2, FLT_EVAL_METHOD != 0), libm's instead */
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD == 0
#define HARP_OWN_FUNCTIONS 1
#else
#define HARP_OWN_FUNCTIONS 0
#endif

#define FLAG_NUMPY 1        /* not computed: an intermediate was not finite */
#define FLAG_HOLDS 2        /* the joint holds unloaded */
#define RELATIVE_FLOOR 1e-12
#define BINDING_TOL 1e-6
#define NPOLY 33            /* doubles per joint written by the kernel's polynomials() */
#define NWRENCH 22          /* F0 F1 M0 M1 (3 each), frame (9, row-major), reference */
#define ROBOT_FIXED 11      /* robot row: L, r, d, ro, rc, mu, mass, com[3], mu_t, cos a[K], sin a[K] */
/* runtime dispatch of the block loops to an AVX2 clone where the CPU has it (GCC's ifunc, glibc);
 * -DHARP_NO_CLONES: the x86-64 baseline only */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__GLIBC__) && !defined(HARP_NO_CLONES)
#define HARP_CLONES 1
#else
#define HARP_CLONES 0
#endif
#if defined(__GNUC__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif
#define JOINT_BLOCK 32      /* joints whose first stage is done together (build_poly_block, holds_unloaded) */
#define WORK_PER_LINK 21    /* workspace doubles per link (+1): R 9, O 3, S 3, F0 3, M0 3 */

enum { FORCE_SLIP = 0, TORSION_SLIP = 1, LIFT_OFF = 2, NO_BINDING = -1 };

#define M_PI_HARP 3.14159265358979323846

/* np.maximum: NaN propagates (C's fmax drops it, and is a library call without -ffast-math) */
static inline double maxp(double a, double b) { double r = (a > b) ? a : b; return (a != a) ? a : r; }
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

static ALWAYS_INLINE void build_poly(const Joint *j, double load_cap, Poly *P)
{
    double ro = j->ro;
    double own = maxp(norm3(j->F0), norm3(j->M0) / ro);
    double f = maxp(own, RELATIVE_FLOOR * j->reference);
    f = (f > 0) ? f : 1.0;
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

/* Poly <-> column q of a structure of arrays x[k][q] (k: the k-th number of Poly, NPOLYD of them) */
#define NPOLYD 38
#define POLY_FIELDS(V, A) V(scale) V(load) V(cap) V(lever) A(FF, 3) A(MM, 3) A(FM, 3) A(force, 5) A(tpos, 3) \
    A(tneg, 3) A(Fe, 2) A(Me, 2) A(X, 3) A(near, 3) V(mu) V(kappa) V(F0F1) V(F1F1)
typedef char poly_is_npolyd_doubles[sizeof(Poly) == NPOLYD * sizeof(double) ? 1 : -1];
static ALWAYS_INLINE void poly_store(const Poly *P, double x[][JOINT_BLOCK], int q)
{
    int k = 0;
#define V_(f) x[k++][q] = P->f;
#define A_(f, len) for (int a = 0; a < len; a++) x[k++][q] = P->f[a];
    POLY_FIELDS(V_, A_)
#undef V_
#undef A_
}

static ALWAYS_INLINE void poly_load(double x[][JOINT_BLOCK], int q, Poly *P)
{
    int k = 0;
#define V_(f) P->f = x[k++][q];
#define A_(f, len) for (int a = 0; a < len; a++) P->f[a] = x[k++][q];
    POLY_FIELDS(V_, A_)
#undef V_
#undef A_
}

/* build_poly of m <= JOINT_BLOCK joints at once, from structure-of-arrays wrenches (x[a][q]) into
 * out[k][q], so that the loop vectorises: the same operations, so every joint's numbers are the
 * scalar ones, bit for bit */
#if HARP_CLONES
__attribute__((target_clones("avx2", "default")))
#endif
static void build_poly_block(int m, double (*restrict F0)[JOINT_BLOCK], double (*restrict F1)[JOINT_BLOCK],
                             double (*restrict M0)[JOINT_BLOCK], double (*restrict M1)[JOINT_BLOCK],
                             double (*restrict E)[JOINT_BLOCK], double reference, double ro,
                             double rc, double mu, double load_cap, double (*restrict out)[JOINT_BLOCK])
{
    for (int q = 0; q < m; q++) {
        double f0[3] = {F0[0][q], F0[1][q], F0[2][q]}, f1[3] = {F1[0][q], F1[1][q], F1[2][q]};
        double m0[3] = {M0[0][q], M0[1][q], M0[2][q]}, m1[3] = {M1[0][q], M1[1][q], M1[2][q]};
        double e[3] = {E[0][q], E[1][q], E[2][q]};
        Joint j;
        Poly P;
        j.F0 = f0; j.F1 = f1; j.M0 = m0; j.M1 = m1; j.e = e;
        j.reference = reference; j.mu = mu; j.ro = ro; j.rc = rc;
        build_poly(&j, load_cap, &P);
        poly_store(&P, out, q);
    }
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
    int force = force_poly(P->mu, FF, MM, FM) >= 0;
    int torsion = FF - MM + P->kappa * fabs(FM) >= 0;
    if (!(force && torsion)) return 0;                     /* no roots to take: it slips */
    double Fe = pval(P->Fe, 2, t), Me = pval(P->Me, 2, t), X = pval(P->X, 3, t);
    double v = clip(normal_force_squared(FF, MM, FM, 1.0, NULL), 0.0, FF);
    int lift = -v * Fe - sqrt(v) * X - FM * Me > 0;
    return lift && v > 0;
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

/* holds_at(j, 0) of m <= JOINT_BLOCK joints at once, in structure of arrays (x[a][q]: component a
 * of joint q): the same operations in the same order as contact_state and margins, each branch
 * computed and selected, so that the loop vectorises (SSE2; AVX2 where the CPU has it) and
 * every joint's answer is the scalar one, bit for bit. ro, rc, mu: the robot's. */
#if HARP_CLONES
__attribute__((target_clones("avx2", "default")))
#endif
static void holds_unloaded(int m, double F0[3][JOINT_BLOCK], double F1[3][JOINT_BLOCK], double M0[3][JOINT_BLOCK],
                           double M1[3][JOINT_BLOCK], double E[3][JOINT_BLOCK], double ro, double rc, double mu,
                           double *restrict out)
{
    const double ro2 = ro * ro;
    for (int q = 0; q < m; q++) {
        double F[3], M[3], FxM[3], MxF[3], n[3];
        for (int a = 0; a < 3; a++) {
            F[a] = F0[a][q] + 0.0 * F1[a][q];
            M[a] = M0[a][q] + 0.0 * M1[a][q];
        }
        double FF = F[0] * F[0] + F[1] * F[1] + F[2] * F[2];
        double MM = M[0] * M[0] + M[1] * M[1] + M[2] * M[2];
        double FM = F[0] * M[0] + F[1] * M[1] + F[2] * M[2];
        FxM[0] = F[1] * M[2] - F[2] * M[1];
        FxM[1] = F[2] * M[0] - F[0] * M[2];
        FxM[2] = F[0] * M[1] - F[1] * M[0];
        double b = MM - ro2 * FF, D = sqrt(b * b + 4 * ro2 * (FM * FM));
        double vq = 2 * (FM * FM) / (b + D), vneg = (D - b) / (2 * ro2);
        double vpos = D > 0 ? vq : 0.0;
        double v = b >= 0 ? vpos : vneg;
        double wx = FxM[0] * FxM[0] + FxM[1] * FxM[1] + FxM[2] * FxM[2];
        double wq = 2 * wx / (MM + ro * ro * FF + D);
        double w = (D + MM + ro * ro * FF > 0) ? wq : 0.0;
        v = v < 0.0 ? 0.0 : v;
        v = v > FF ? FF : v;
        w = w < 0.0 ? 0.0 : w;
        w = w > FF ? FF : w;
        double FN = sqrt(v), Ff = sqrt(w);
        double rest = MM - ro * ro * (Ff * Ff);
        rest = ((rest > 0.0) | (rest != rest)) ? rest : 0.0;
        double Mt_n = FM / FN, Mt_r = sqrt(rest);
        double Mt = FN > 0 ? Mt_n : Mt_r;
        double sN = -FN, c = -Mt;
        MxF[0] = M[1] * F[2] - M[2] * F[1];
        MxF[1] = M[2] * F[0] - M[0] * F[2];
        MxF[2] = M[0] * F[1] - M[1] * F[0];
        double den = ro * FF + c * c / ro;
        for (int a = 0; a < 3; a++) {
            double num = (ro * sN) * F[a] - MxF[a] + (c / ro) * M[a], x = num / den;
            n[a] = den > 0 ? x : E[a][q];
        }
        double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        double lift = (n[0] / nn) * E[0][q] + (n[1] / nn) * E[1][q] + (n[2] / nn) * E[2][q];
        double force = mu * FN - Ff, torsion = mu * FN - fabs(Mt) / rc;
        out[q] = ((force >= 0) & (torsion >= 0) & (lift > 0)) ? 1.0 : 0.0;
    }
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

/* cbrt, branch-free so that quartic_block's loop vectorises (FreeBSD's s_cbrt.c, Bruce Evans):
 * |x|^(1/3) to 5 bits from the exponent (the high word divided by 3, by a 32 x 32 -> 64
 * multiply), to 23 bits by a polynomial, rounded to 22 bits and one Newton step: within 0.667
 * ulp; subnormal x by way of x 2^54; 0, inf and NaN as they are (inf, NaN: x + x). libm's cbrt
 * and its scalbn were a twentieth of the closed form's time. */
static ALWAYS_INLINE double cbrt_harp(double x)
{
#if !HARP_OWN_FUNCTIONS
    return cbrt(x);
#else
    const double P0 = 1.87595182427177009643, P1 = -1.88497979543377169875, P2 = 1.621429720105354466140,
                 P3 = -0.758397934778766047437, P4 = 0.145996192886612446982, TWO54 = 18014398509481984.0;
    uint64_t bits, tiny_bits, tb;
    double tiny = x * TWO54, t;
    memcpy(&bits, &x, sizeof bits);
    memcpy(&tiny_bits, &tiny, sizeof tiny_bits);
    uint64_t sign = bits & 0x8000000000000000u, hx = (bits >> 32) & 0x7fffffffu;
    int sub = hx < 0x00100000u;                          /* zero or subnormal */
    uint64_t h = sub ? (tiny_bits >> 32) & 0x7fffffffu : hx, b = sub ? 696219795u : 715094163u;
    tb = sign | (((h * 0xaaaaaaabu) >> 33) + b) << 32;  /* h / 3 + b in the high word */
    memcpy(&t, &tb, sizeof t);
    double r = (t * t) * (t / x);
    t = t * ((P0 + r * (P1 + r * P2)) + ((r * r) * r) * (P3 + r * P4));
    memcpy(&tb, &t, sizeof tb);                          /* away from zero to 22 bits */
    tb = (tb + 0x80000000u) & 0xffffffffc0000000u;
    memcpy(&t, &tb, sizeof t);
    double s = t * t, w = t + t;
    r = x / s;
    r = (r - t) / (w + r);
    t = t + t * r;
    return (x == 0.0) ? x : (hx >= 0x7ff00000u ? x + x : t);
#endif
}

/* The largest real root of m^3 + A m^2 + B m + C (Cardano / trigonometric), polished */
static double cubic_largest(double A, double B, double C)
{
    double P = B - A * A / 3, Q = 2 * A * A * A / 27 - A * B / 3 + C;
    double disc = Q * Q / 4 + P * P * P / 27, m;
    if (disc > 0) {
        double h = -Q / 2, u3 = h + copysign(sqrt(disc), h), u = cbrt_harp(u3);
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

/* quartic_roots of the force quartics of m <= JOINT_BLOCK joints at once, from build_poly_block's
 * columns (the quartic in t / lever, as joint_payload_at passes it): z[r][q] the roots, z[4][q]
 * 1 where quartic_roots returns 1. Three vectorised loops (one of them cbrt_harp) around a scalar
 * one (the rare trigonometric case of the cubic); every step as in quartic_roots and
 * cubic_largest, each branch computed and selected, so every joint's numbers are the scalar
 * ones, bit for bit. */
#define POLY_LEVER 3        /* rows of build_poly_block's out: lever, force[0..4] */
#define POLY_FORCE 13
#if HARP_CLONES
__attribute__((target_clones("avx2", "default")))
#endif
static void quartic_block(int m, double (*restrict poly)[JOINT_BLOCK], double (*restrict z)[JOINT_BLOCK])
{
    double A_[JOINT_BLOCK], B_[JOINT_BLOCK], P_[JOINT_BLOCK], Q_[JOINT_BLOCK], D_[JOINT_BLOCK], U_[JOINT_BLOCK];
    double C_[JOINT_BLOCK], a_[JOINT_BLOCK], p_[JOINT_BLOCK], q_[JOINT_BLOCK], bad_[JOINT_BLOCK];
    for (int q = 0; q < m; q++) {
        double c[5], scale = 1.0, big = 0.0;
        for (int k = 0; k < 5; k++, scale *= poly[POLY_LEVER][q]) c[k] = poly[POLY_FORCE + k][q] * scale;
        for (int k = 0; k < 5; k++) big = maxp(big, fabs(c[k]));
        int bad = !(big > 0) | !isfinite(big);
        for (int k = 0; k < 5; k++) c[k] = c[k] / big;
        bad |= !(fabs(c[4]) >= 1e-2) | !(fabs(c[0]) >= 1e-8);
        double a = c[3] / c[4], b = c[2] / c[4], cc = c[1] / c[4], d = c[0] / c[4];
        double p = b - 3 * a * a / 8, qq = cc - a * b / 2 + a * a * a / 8;
        double r = d - a * cc / 4 + a * a * b / 16 - 3 * a * a * a * a / 256;
        double A = p, B = p * p / 4 - r, C = -(qq * qq) / 8;
        double P = B - A * A / 3, Q = 2 * A * A * A / 27 - A * B / 3 + C;
        double disc = Q * Q / 4 + P * P * P / 27, h = -Q / 2;
        A_[q] = A; B_[q] = B; P_[q] = P; Q_[q] = Q; D_[q] = disc; U_[q] = h + copysign(sqrt(disc), h);
        a_[q] = a; p_[q] = p; q_[q] = qq; bad_[q] = bad ? 1.0 : 0.0; C_[q] = C;
    }
    for (int q = 0; q < m; q++) U_[q] = cbrt_harp(U_[q]);
    for (int q = 0; q < m; q++) {                     /* cubic_largest's start, scalar */
        double A = A_[q], P = P_[q], mm;
        if (D_[q] > 0) {
            double u = U_[q];
            mm = (u != 0 ? u - P / (3 * u) : 0.0) - A / 3;
        } else if (P < 0) {
            double rr = sqrt(-P / 3), arg = clip((-Q_[q] / 2) / (rr * rr * rr), -1.0, 1.0);
            mm = 2 * rr * cos(acos(arg) / 3) - A / 3;
        } else {
            mm = -A / 3;
        }
        U_[q] = mm;
    }
    for (int q = 0; q < m; q++) {
        double A = A_[q], B = B_[q], C = C_[q], mm = U_[q], a = a_[q], p = p_[q], qq = q_[q];
        for (int k = 0; k < 2; k++) {
            double f = ((mm + A) * mm + B) * mm + C, df = (3 * mm + 2 * A) * mm + B, step = f / df;
            mm = ((df != 0) & (fabs(step) < 0.1 * (1 + fabs(mm)))) ? mm - step : mm;
        }
        double s2 = sqrt(2 * mm);
        int bad = (bad_[q] != 0.0) | !(mm > 0) | !(s2 >= 1e-12);
        double D[2] = {-2 * p - 2 * mm - 2 * qq / s2, -2 * p - 2 * mm + 2 * qq / s2}, sign[2] = {1, -1};
        for (int h = 0; h < 2; h++) {
            double centre = sign[h] * s2 / 2 - a / 4, w = sqrt(D[h]) / 2, im = sqrt(-D[h]) / 2;
            double pair = (im <= 1e-4 * (1.0 + fabs(centre))) ? centre : NAN;
            z[2 * h][q] = D[h] >= 0 ? centre + w : pair;
            z[2 * h + 1][q] = D[h] >= 0 ? centre - w : pair;
        }
        for (int k = 0; k < 4; k++) bad |= isinf(z[k][q]) != 0;
        z[4][q] = bad ? 1.0 : 0.0;
    }
}

/* the torsion and F.M quadratics' roots and the smallest transmitted force (joint_payload_at's
 * candidates after the quartic's) of m <= JOINT_BLOCK joints at once, into z[5..11][q]: each
 * quadratic_roots case computed and selected, bit for bit quadratic_roots. */
#define NROOTS 12           /* quartic_block's 4 roots and flag, quadratics_block's 7 */
#define POLY_FM 10
#define POLY_TPOS 18
#define POLY_TNEG 21
#define POLY_F0F1 36
#if HARP_CLONES
__attribute__((target_clones("avx2", "default")))
#endif
static void quadratics_block(int m, double (*restrict poly)[JOINT_BLOCK], double (*restrict z)[JOINT_BLOCK])
{
    static const int rows[3] = {POLY_TPOS, POLY_TNEG, POLY_FM};
    for (int h = 0; h < 3; h++) {
        const int row = rows[h];
        for (int q = 0; q < m; q++) {
            double c0 = poly[row][q], c1 = poly[row + 1][q], c2 = poly[row + 2][q];
            double disc = c1 * c1 - 4 * c0 * c2;
            int linear = fabs(c2) <= 1e-14 * (fabs(c0) + fabs(c1));
            double qq = -0.5 * (c1 + copysign(sqrt(disc), c1)), lin = -c0 / c1, r0 = qq / c2, r1 = c0 / qq;
            int real = disc >= 0;
            z[5 + 2 * h][q] = linear ? lin : (real ? r0 : NAN);
            z[6 + 2 * h][q] = linear ? NAN : (real ? r1 : NAN);
        }
    }
    for (int q = 0; q < m; q++) z[11][q] = -poly[POLY_F0F1][q] / poly[POLY_F0F1 + 1][q];
}

/* _newton: 3 Newton steps on the force quartic, its value from the quadratics; *slow is set
 * where the next step would exceed CONVERGED of the root (Polynomials.force_roots). Two
 * shortcuts that change no candidate: a root that has converged (a step below 1e-14 of it)
 * takes no more steps (they would move it by rounding only), and a root that no 3 steps can
 * bring into (0, cap) is dropped (NaN) unpolished: each step moves it by less than 0.1 (1 + |t|),
 * so from t <= -0.375 three end below 0.729 t + 0.271 < 0, and from t >= 1.375 cap + 0.375
 * above 0.729 t - 0.271 > cap (a third of the joints' quartics have a root in [-1, -0.375)).
 * Unlike the numpy code, a dropped root never marks the joint slow (it only could where it
 * has not converged, a near-double root out of range; in a review's 1.2e6 dropped roots over
 * 4.4e6 joints none did, and the payloads were the old bound's, bit for bit). */
#define CONVERGED 1e-9
static void polish(const Poly *P, double *t, double cap, int *slow)
{
    const double *c = P->force;
    double dc[4] = {c[1], 2 * c[2], 3 * c[3], 4 * c[4]};
    for (int r = 0; r < 4; r++) {
        double x = t[r];
        if (x != x) continue;                             /* no root: stays NaN */
        if (x <= -0.375 || x >= 1.375 * cap + 0.375) { t[r] = NAN; continue; }
        for (int k = 0; k <= 3; k++) {
            double f = force_poly(P->mu, pval(P->FF, 3, x), pval(P->MM, 3, x), pval(P->FM, 3, x));
            double df = pval(dc, 4, x), step = df != 0 ? f / df : 0.0;
            if (k == 3) {
                if (fabs(step) > CONVERGED * fabs(x)) *slow = 1;
            } else if (fabs(step) < 0.1 * (1 + fabs(x))) {
                x -= step;
                if (fabs(step) <= 1e-14 * fabs(x)) break;  /* converged */
            }
        }
        t[r] = x;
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

/* -- the hard joints, decided here ---------------------------------------------------------- */
/* The real roots of P_f on (0, cap], bracketed between the real roots of its derivatives
 * (real_roots) on the expanded coefficients, then polished by Newton steps on P_f from its
 * quadratics (as _polish does to the companion matrix's eigenvalues); the derivative's roots
 * in (0, cap] (near-double roots, which may or may not cross) are added as extra candidates.
 * Returns the number written to out (at most 7). */
static int force_candidates(const Poly *P, double cap, double *out)
{
    double roots[8], crit[8], dc[4] = {P->force[1], 2 * P->force[2], 3 * P->force[3], 4 * P->force[4]};
    int ncrit, m = real_roots(P->force, 4, 0.0, cap, roots, crit, &ncrit), n = 0;
    for (int k = 0; k < m; k++) {
        double x = roots[k];
        for (int s = 0; s < 3; s++) {
            double f = force_poly(P->mu, pval(P->FF, 3, x), pval(P->MM, 3, x), pval(P->FM, 3, x));
            double df = pval(dc, 4, x), step = df != 0 ? f / df : 0.0;
            if (fabs(step) < 0.1 * (1 + fabs(x))) x -= step;
        }
        out[n++] = x;
    }
    for (int k = 0; k < ncrit; k++) out[n++] = crit[k];
    return n;
}

/* The last load (scaled) in [a, b] at which the joint holds by the exact test, bisected 60
 * times (numpy_first_slip's narrow-interval bisection): a holds, b need not. */
static double bisect_exact(const Joint *j, double load, double a, double b)
{
    for (int k = 0; k < 60; k++) {
        double c = 0.5 * (a + b);
        if (holds_at(j, c * load)) a = c; else b = c;
    }
    return a;
}

/* -- one joint: payload (N), flags ---------------------------------------------------------- */
/* pre: build_poly(j, load_cap), or NULL (then built here); holds0: holds_at(j, 0), or -1 (then
 * decided here); roots: quartic_block's column of the joint (4 roots, then the flag), or NULL */
static int joint_payload_at(const Joint *j, double load_cap, const Poly *pre, int holds0, const double *roots,
                            double *payload, double *fs)
{
    Poly own;
    if (!pre) build_poly(j, load_cap, &own);
    const Poly *P = pre ? pre : &own;
    *fs = P->scale;
    if (holds0 < 0) holds0 = holds_at(j, 0.0);
    if (!holds0) {                                         /* slips unloaded: payload 0 */
        *payload = 0.0;
        return isfinite(P->scale) ? 0 : FLAG_NUMPY;
    }
    if (P->lever == 0.0) {                                 /* beyond the payload's link: it holds */
        *payload = INFINITY;                               /* every load (docs/model.md §3.1) */
        return isfinite(P->scale) ? FLAG_HOLDS : FLAG_NUMPY;
    }
    if (!isfinite(P->load) || !isfinite(P->cap) || !isfinite(P->scale)) return FLAG_NUMPY;
    double cand[48], cap = P->cap, old[5], scale = 1.0;
    int nc = 0;
    int slow;
    if (roots) {
        for (int k = 0; k < 4; k++) cand[k] = roots[k];
        slow = roots[4] != 0.0;
    } else {
        for (int k = 0; k < 5; k++, scale *= P->lever) old[k] = P->force[k] * scale;   /* in t / lever */
        slow = quartic_roots(old, cand);
    }
    if (!slow) {
        for (int k = 0; k < 4; k++) cand[k] *= P->lever;
        polish(P, cand, P->cap, &slow);
        nc = 4;
    }
    if (slow) nc = force_candidates(P, cap, cand);        /* Ferrari not to be trusted here */
    if (roots) {                                           /* quadratics_block's */
        for (int k = 0; k < 7; k++) cand[nc + k] = roots[5 + k];
    } else {
        quadratic_roots(P->tpos, cand + nc);
        quadratic_roots(P->tneg, cand + nc + 2);
        quadratic_roots(P->FM, cand + nc + 4);
        cand[nc + 6] = -P->F0F1 / P->F1F1;
    }
    cand[nc + 7] = cap;
    nc += 8;
    int m0 = 0;                                            /* those in (0, cap), then cap once */
    for (int k = 0; k < nc; k++) {
        double x = cand[k];
        if (x > 0 && x < cap) cand[m0++] = x;
    }
    cand[m0++] = cap;
    nc = m0;
    sort(cand, nc);
    double t, hi;
    first_failure(P, cand, nc, &t, &hi);
    double reach = hi < cap ? hi : cap;
    if (may_reach_rim(P, reach)) {                        /* add the rim crossings up to there */
        double R[9], crit[8], hi_rim;
        int ncrit, n = nc;
        rim_poly(P, R);
        for (int k = 0; k < 9; k++)
            if (!isfinite(R[k])) return FLAG_NUMPY;
        int m = real_roots(R, 8, 0.0, reach, cand + nc, crit, &ncrit);
        for (int k = 0; k < m; k++) {
            double x = sign_change(P, polish_rim(P, R, cand[nc + k]));
            cand[n++] = (x > 0 && x <= cap) ? x : cap;
        }
        for (int k = 0; k < ncrit; k++) {                  /* touching roots: harmless extras */
            double x = sign_change(P, crit[k]);
            if (x > 0 && x <= cap) cand[n++] = x;
        }
        sort(cand, n);
        first_failure(P, cand, n, &t, &hi_rim);
        /* the octic can lose most digits (a nearly axial pull): where the exact test does not
         * hold just below the crossing and fail just above it, bisect the exact test between
         * the last candidate below that holds and the crossing's failing interval */
        if (isfinite(t) && !(holds_at(j, t * (1 - 1e-9) * P->load) && !holds_at(j, t * (1 + 1e-9) * P->load))) {
            double lo = 0.0;
            for (int k = 0; k < n && cand[k] < t; k++)
                if (holds_at(j, cand[k] * (1 - 1e-9) * P->load)) lo = cand[k] * (1 - 1e-9);
            t = bisect_exact(j, P->load, lo, hi_rim);
        }
    }
    if (isfinite(t) && hi - t <= 1e-6 * maxp(t, 1e-3)) t = bisect_exact(j, P->load, t, 0.5 * (t + hi));
    *payload = t * P->load;
    return FLAG_HOLDS;
}

static int joint_payload(const Joint *j, double load_cap, double *payload, double *fs)
{
    return joint_payload_at(j, load_cap, NULL, -1, NULL, payload, fs);
}
/* -- tendon friction (docs/model.md §8, harp_nlp/model/tendons.py) --------------------------- */
/* atan2(y, x) for y >= 0, in [0, pi], branch-free so that tendon_block's loops vectorise: the
 * octant (t = a / b = min(y, |x|) / max(y, |x|) <= 1; above 0.66, (a - b) / (a + b)), then Cephes'
 * atan on |t| <= 0.66 (t + t z P(z) / Q(z), z = t^2) and the octant's multiple of pi/4 added in
 * two parts (the low part of pi/2 kept). Against glibc's atan2 on 2e7 random arguments (angles in
 * [0, pi], small angles, tiny arguments, a one-off check): at most 2 ulp, 12 of them above 1 ulp;
 * tests/test_clib.py holds it to 2 ulp of numpy's arctan2. NaN in, NaN out. */
static ALWAYS_INLINE double atan2_pos(double y, double x)
{
    const double PIO2 = 1.57079632679489661923, PIO4 = 7.85398163397448309616e-1, MB = 6.123233995736765886130e-17;
    double ax = fabs(x);
    int swap = y > ax, big, neg = x < 0.0;
    double a = swap ? ax : y, b = swap ? y : ax;
    big = a > 0.66 * b;
    double num = big ? a - b : a, den = big ? a + b : b;
    den = den == 0.0 ? 1.0 : den;
    double t = num / den, z = t * t;
    double P = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z
                - 1.228866684490136173410e2) * z - 6.485021904942025371773e1;
    double Q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z
                + 4.853903996359136964868e2) * z + 1.945506571482613964425e2;
    double r0 = t * (z * P / Q) + t;
    double H = big ? PIO4 : 0.0, L = big ? 0.5 * MB : 0.0, S = 1.0;
    H = swap ? PIO2 - H : H; L = swap ? MB - L : L; S = swap ? -S : S;
    H = neg ? 2.0 * PIO2 - H : H; L = neg ? 2.0 * MB - L : L; S = neg ? -S : S;
    double th = H + (L + S * r0);
    return (x != x || y != y) ? x + y : th;
}

/* the angle between u and v, atan2(|u x v|, u . v), in [0, pi] (tendons.turn_angle) */
static ALWAYS_INLINE double turn_angle(const double *u, const double *v)
{
    double c[3];
    cross3(u, v, c);
    return atan2_pos(norm3(c), dot3(u, v));
}

/* -- kinematics and wrenches of one snake, and its payload (kinematics.link_frames,
 *    wrench.joint_wrenches, closed_form.payload_batch) ------------------------------------- */
typedef struct {
    const double *rob;              /* robot row, ROBOT_FIXED + 2K */
    int n, K, state;
    double load_cap;
    int one_by_one;                 /* 1: no block loops, every joint by itself (the benchmark's
                                       reference; the same numbers) */
    int load_link;                  /* the payload's link, 1..n; 0: the distal link n */
    int nloads;                     /* known point loads (docs/model.md §3.1), each LOAD_DOUBLES: */
    const double *loads;            /* link (1..n), point[3] (its frame), force[3], moment[3] (world) */
    int tensions_only;              /* 1: out->tensions alone (pulled, released: the joints' payloads
                                       are not computed; harp_payload's second pass). Last, so that
                                       an initializer without it leaves it 0 */
} Snake;

#define LOAD_DOUBLES 10
static const double ZERO3[3] = {0.0, 0.0, 0.0};

/* every packed load's link in [1, n] (snake_core reads link k's pose: it must exist) */
static inline int packed_links_ok(const double *loads, long count, int n)
{
    for (long q = 0; q < count; q++)
        if (!(loads[LOAD_DOUBLES * q] >= 1 && loads[LOAD_DOUBLES * q] <= n)) return 0;
    return 1;
}

/* the known loads' part of joint i's (0-based) wrench, added to F, M (docs/model.md §3.1,
 * model/loads.py): every load on a link k > i adds f and (P - c) x f + m about c = O_i, with
 * P = O_k + R_k p */
static void add_known_loads(const Snake *s, const double *R, const double *O, int i, double *F, double *M)
{
    const double *c = O + 3 * i;
    for (int l = 0; l < s->nloads; l++) {
        const double *ld = s->loads + LOAD_DOUBLES * l, *p = ld + 1, *f = ld + 4, *m = ld + 7;
        int k = (int)ld[0];
        if (k <= i) continue;
        const double *Rk = R + 9 * k, *Ok = O + 3 * k;
        double arm[3], mo[3];
        for (int a = 0; a < 3; a++)
            arm[a] = (Ok[a] + (Rk[3 * a] * p[0] + Rk[3 * a + 1] * p[1] + Rk[3 * a + 2] * p[2])) - c[a];
        cross3(arm, f, mo);
        for (int a = 0; a < 3; a++) {
            F[a] += f[a];
            M[a] += mo[a] + m[a];
        }
    }
}

typedef struct {
    double *per_link;               /* n payloads (N); NaN where flagged */
    unsigned char *flags;           /* n, or NULL */
    double *tensions;               /* n x K segment tensions, or NULL */
    double *wrench;                 /* n x NWRENCH, or NULL */
    int weakest;                    /* 0-based, -1: unbounded or flagged */
    int binding;                    /* FORCE_SLIP.. at the weakest joint's payload, NO_BINDING */
    int holds;                      /* the weakest joint holds unloaded */
    int flagged;                    /* some joint not computed (FLAG_NUMPY) */
    int capstan;                    /* refused: a mu_t W_{k,i} beyond HARP_MAX_CAPSTAN_EXPONENT */
} Out;

static inline void joint_at(const Snake *s, const double *R, const double *O, const double *P,
                            const double *u, const double *F0, const double *M0, int i, double ref,
                            Joint *j, double *e, double *M1)
{
    const double *Rp = R + 9 * i, *c = O + 3 * i;          /* link i-1 = the joint i+1 (1-based) */
    double lever[3];
    for (int a = 0; a < 3; a++) {
        e[a] = Rp[3 * a];
        lever[a] = P[a] - c[a];
    }
    int reached = i < (s->load_link > 0 ? s->load_link : s->n);   /* joint i+1 <= the payload's link */
    if (reached) cross3(lever, u, M1);
    else M1[0] = M1[1] = M1[2] = 0.0;
    j->F0 = F0; j->F1 = reached ? u : ZERO3; j->M0 = M0; j->M1 = M1; j->e = e;
    j->reference = ref; j->ro = s->rob[3]; j->rc = s->rob[4]; j->mu = s->rob[5];
}

/* sin and cos of x[0..m-1] (|x| < 2^20 pi/2, which checked angles are: HARP_MAX_ANGLE), branch-free
 * so that the loop vectorises (an AVX2 clone where the CPU has it): x = k pi/2 + r with k the
 * nearest integer (the 1.5 2^52 rounding) and r, |r| <= pi/4, in two doubles r + y from pi/2 in
 * four parts (fdlibm's pio2_1, _2, _3 of 33 bits, so k pio2_j is exact, and pio2_3t; TwoSum
 * keeps each subtraction's error), then fdlibm's __kernel_sin and __kernel_cos with the tail y
 * (FreeBSD's k_sin.c, k_cos.c) and the quadrant k mod 4. Within 1 ulp of glibc's sin and cos
 * on 2e7 random angles in [-1e6, 1e6] rad and near multiples of pi/2 (tests/test_clib.py holds
 * it to 1 ulp of numpy's); NaN in, NaN out. libm's sincos was an eighth of the closed form's
 * time, with its rounding-mode save and restore. sincos_one is one angle, sincos_block the
 * loop over many. */
static ALWAYS_INLINE void sincos_one(double v, double *sn, double *cs)
{
#if !HARP_OWN_FUNCTIONS
    *sn = sin(v);
    *cs = cos(v);
#else
    const double TWO_OVER_PI = 6.36619772367581382433e-01, ROUND = 6755399441055744.0;   /* 1.5 2^52 */
    const double P1 = 1.57079632673412561417e+00, P2 = 6.07710050630396597660e-11;
    const double P3 = 2.02226624871116645580e-21, P3T = 8.47842766036889956997e-32;
    const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                 S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                 S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
    const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                 C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                 C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
    double kr = v * TWO_OVER_PI + ROUND, k = kr - ROUND;
    double r1 = v - k * P1;                          /* exact: k P1 is, and r1 is near v */
    double w = k * P2, r2 = r1 - w;                  /* TwoSum of r1 and -w */
    double bb = r2 - r1, e2 = (r1 - (r2 - bb)) + (-w - bb);
    double w3 = k * P3, r3 = r2 - w3;                /* TwoSum of r2 and -w3 */
    double b3 = r3 - r2, e3 = (r2 - (r3 - b3)) + (-w3 - b3);
    double tail = (e2 + e3) - k * P3T;
    double r = r3 + tail, y = (r3 - r) + tail;       /* Fast2Sum: |r3| >= |tail| */
    double z = r * r, ww = z * z;
    double rs = S2 + z * (S3 + z * S4) + z * ww * (S5 + z * S6), vv = z * r;
    double s_ = r - ((z * (0.5 * y - vv * rs) - y) - vv * S1);
    double rc = z * (C1 + z * (C2 + z * C3)) + ww * ww * (C4 + z * (C5 + z * C6));
    double hz = 0.5 * z, one_hz = 1.0 - hz;
    double c_ = one_hz + (((1.0 - one_hz) - hz) + (z * rc - r * y));
    uint64_t bits;                                   /* kr's ulp is 1: its low bits are k mod 4 */
    memcpy(&bits, &kr, sizeof bits);
    uint64_t kq = bits & 3u;
    int swap = (kq & 1u) != 0, ns = (kq & 2u) != 0, nc = ((kq + 1u) & 2u) != 0;
    double so = swap ? c_ : s_, co = swap ? s_ : c_;
    so = ns ? -so : so;
    *sn = v == 0.0 ? v : so;                         /* sin(-0) = -0 */
    *cs = nc ? -co : co;
#endif
}

#if HARP_CLONES
__attribute__((target_clones("avx2", "default")))
#endif
static void sincos_block(int m, const double *restrict x, double *restrict sn, double *restrict cs)
{
    for (int q = 0; q < m; q++) sincos_one(x[q], sn + q, cs + q);
}

/* link i's frame from link i-1's (A, Op), eqs. (4)-(5): R_i = R_{i-1} Rx(th) Ry(ph) Rx(-th),
 * O_i = O_{i-1} + L R_i x (kinematics.link_frames); cp, sp, c, sn: cos and sin of phi and theta */
static void next_frame(const double *A, const double *Op, double L, double cp, double sp, double c, double sn,
                       double *Ri, double *Oi)
{
    double rel[9] = {cp, -sn * sp, c * sp,
                     sn * sp, c * c + sn * sn * cp, c * sn * (1 - cp),
                     -c * sp, c * sn * (1 - cp), sn * sn + c * c * cp};
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            Ri[3 * a + b] = A[3 * a] * rel[b] + A[3 * a + 1] * rel[3 + b] + A[3 * a + 2] * rel[6 + b];
    for (int a = 0; a < 3; a++) Oi[a] = Op[a] + L * Ri[3 * a];
}

/* cos phi, sin phi, cos theta, sin theta of the next min(left, JOINT_BLOCK) joints, sc[0..3][q] */
static void angles_block(int left, const double *phi, const double *theta, double sc[4][JOINT_BLOCK])
{
    int m = left < JOINT_BLOCK ? left : JOINT_BLOCK;
    sincos_block(m, phi, sc[1], sc[0]);
    sincos_block(m, theta, sc[3], sc[2]);
}

/* the frames R (row-major) and origins O (3 (n + 1)) of links 0..n (link 0: the world); R holds
 * 9 (n + 1) doubles, or with rolling only the last two frames (18 doubles, link i's at i & 1) */
static void frames(int n, double L, const double *phi, const double *theta, double *R, int rolling, double *O)
{
    double sc[4][JOINT_BLOCK];
    const int mask = rolling ? 1 : -1;
    memset(R, 0, 9 * sizeof(double));
    R[0] = R[4] = R[8] = 1.0;
    O[0] = O[1] = O[2] = 0.0;
    for (int i = 1; i <= n; i++) {
        int q = (i - 1) % JOINT_BLOCK;
        if (q == 0) angles_block(n - i + 1, phi + i - 1, theta + i - 1, sc);
        next_frame(R + 9 * ((i - 1) & mask), O + 3 * (i - 1), L, sc[0][q], sc[1][q], sc[2][q], sc[3][q],
                   R + 9 * (i & mask), O + 3 * i);
    }
}

/* tendon k's segment across joint i: its entry into link i, A = p_{i,k} (eq. 1), and
 * seg = p'_{i-1,k} - A toward link i-1's channel exit (eq. 2); Ri, Oi link i's pose, Rp, c
 * link i-1's (wrench.joint_wrenches) */
static inline void tendon_segment(const double *Ri, const double *Rp, const double *Oi, const double *c, double r,
                                  double d, double ca, double sa, double *A, double *seg)
{
    double p1 = r * ca, p2 = r * sa;
    for (int a = 0; a < 3; a++) {
        A[a] = Oi[a] + (Ri[3 * a] * 0.0 + Ri[3 * a + 1] * p1 + Ri[3 * a + 2] * p2);
        seg[a] = c[a] + (Rp[3 * a] * d + Rp[3 * a + 1] * p1 + Rp[3 * a + 2] * p2) - A[a];
    }
}

/* the segment's exit turn at link i-1 and entry turn at link i (docs/model.md §8.1,
 * tendons.tendon_wraps): s = -seg runs from exit to entry */
static inline void turns(const double *Ri, const double *Rp, const double *seg, double *out_turn, double *in_turn)
{
    double sgm[3] = {-seg[0], -seg[1], -seg[2]}, xp[3] = {Rp[0], Rp[3], Rp[6]}, xi[3] = {Ri[0], Ri[3], Ri[6]};
    *out_turn = turn_angle(xp, sgm);
    *in_turn = turn_angle(sgm, xi);
}

/* whether every capstan exponent mu_t W_{k,i} is within HARP_MAX_CAPSTAN_EXPONENT (docs/model.md
 * §8.6, tendons.check_capstan), checked before any exp is taken. Each turn is at most pi, so
 * mu_t 2 pi n within the limit needs no wraps; else the wraps of every tendon, joint by joint. */
static int capstan_ok(const Snake *s, const double *R, const double *O)
{
    const int n = s->n, K = s->K;
    const double *rob = s->rob, *ca = rob + ROBOT_FIXED, *sa = rob + ROBOT_FIXED + K, mut = rob[10];
    if (mut * (2.0 * M_PI_HARP) * n <= HARP_MAX_CAPSTAN_EXPONENT) return 1;
    for (int k = 0; k < K; k++) {
        double w = 0.0;
        for (int i = 0; i < n; i++) {
            double A[3], seg[3], out_turn, in_turn;
            tendon_segment(R + 9 * (i + 1), R + 9 * i, O + 3 * (i + 1), O + 3 * i, rob[1], rob[2], ca[k], sa[k],
                           A, seg);
            turns(R + 9 * (i + 1), R + 9 * i, seg, &out_turn, &in_turn);
            w += out_turn + in_turn;
            if (!(mut * (w - in_turn) <= HARP_MAX_CAPSTAN_EXPONENT)) return 0;
        }
    }
    return 1;
}

/* joint i's (0-based) wrench parts per newton of each segment tension (tendons.TendonLoads):
 * F0(T) = GF + sum_k T_k f_k, M0(T) = GM + sum_k T_k m_k; the wraps W_{k,i+1} updated in wrap */
static void unit_wrench(const Snake *s, const double *R, const double *O, const double *S, const double *weight,
                        int i, double *wrap, double *f, double *m, double *GF, double *GM, double *W)
{
    const int n = s->n, K = s->K;
    const double *rob = s->rob, *ca = rob + ROBOT_FIXED, *sa = rob + ROBOT_FIXED + K;
    const double *Ri = R + 9 * (i + 1), *Rp = R + 9 * i, *Oi = O + 3 * (i + 1), *c = O + 3 * i;
    for (int k = 0; k < K; k++) {
        double A[3], seg[3], arm[3], out_turn, in_turn;
        tendon_segment(Ri, Rp, Oi, c, rob[1], rob[2], ca[k], sa[k], A, seg);
        if (wrap) {
            turns(Ri, Rp, seg, &out_turn, &in_turn);
            wrap[k] += out_turn + in_turn;
            W[k] = wrap[k] - in_turn;
        }
        double len = norm3(seg);
        for (int a = 0; a < 3; a++) {
            f[3 * k + a] = seg[a] / len;
            arm[a] = A[a] - c[a];
        }
        cross3(arm, f + 3 * k, m + 3 * k);
    }
    double count = (double)(n - i), arm[3];
    for (int a = 0; a < 3; a++) {
        GF[a] = count * weight[a];
        arm[a] = S[3 * (i + 1) + a] - count * c[a];
    }
    cross3(arm, weight, GM);
    add_known_loads(s, R, O, i, GF, GM);
}

static void wrench_at_tensions(int K, const double *f, const double *m, const double *GF, const double *GM,
                               const double *T, double *F0, double *M0)
{
    for (int a = 0; a < 3; a++) {
        double F = 0.0, M = 0.0;
        for (int k = 0; k < K; k++) {
            F += T[k] * f[3 * k + a];
            M += T[k] * m[3 * k + a];
        }
        F0[a] = GF[a] + F;
        M0[a] = GM[a] + M;
    }
}

/* the wrench (F0, M0) of joint i at segment tensions T */
static void worst_wrench(const Snake *s, const double *R, const double *O, const double *S, const double *weight,
                         const double *T, int i, double *F0, double *M0)
{
    double f[3 * HARP_MAX_TENDONS], m[3 * HARP_MAX_TENDONS], GF[3], GM[3];
    unit_wrench(s, R, O, S, weight, i, NULL, f, m, GF, GM, NULL);
    wrench_at_tensions(s->K, f, m, GF, GM, T, F0, M0);
}

#define WORST_VERTEX_TENDONS 6     /* tendons.VERTEX_TENDONS */
#define WORST_SWEEPS 1
#define WORST_GOLDEN 8
#define POLISH_GOLDEN 16           /* tendons.POLISH_GOLDEN */
#if WORST_GOLDEN > POLISH_GOLDEN
#error "golden_section's arrays hold POLISH_GOLDEN evaluations"
#endif
#define GOLDEN 0.6180339887498949

typedef struct {                    /* one joint's closed form as a function of its tensions */
    const Snake *s;
    Joint *j;                       /* F1, M1, axis, reference, contact; F0, M0 set per call */
    const double *f, *m, *GF, *GM;
    int flags;                      /* FLAG_NUMPY where an evaluation was not finite */
} Box;

typedef struct {                    /* the best point of the box search so far */
    double *T, P, fs;
    int holds;
} Best;

static double box_payload(Box *b, const double *T, double *fs, int *holds)
{
    double F0[3], M0[3], pay = NAN;
    wrench_at_tensions(b->s->K, b->f, b->m, b->GF, b->GM, T, F0, M0);
    b->j->F0 = F0;
    b->j->M0 = M0;
    int fl = joint_payload(b->j, b->s->load_cap, &pay, fs);
    b->j->F0 = b->j->M0 = NULL;
    b->flags |= fl & FLAG_NUMPY;
    *holds = (fl & FLAG_HOLDS) != 0;
    return pay;
}

/* a golden section of n evaluations (n <= POLISH_GOLDEN) on T_k in [a, bb], the other tensions
 * at the best point, which then moves to its strictly better points in evaluation order
 * (tendons.search_box_minimum's section, ported exactly) */
static void golden_section(Box *b, int k, double a, double bb, int n, Best *best)
{
    double xs[POLISH_GOLDEN], ps[POLISH_GOLDEN], fss[POLISH_GOLDEN], Tc[HARP_MAX_TENDONS];
    int hs[POLISH_GOLDEN], seen = 0;
    memcpy(Tc, best->T, sizeof(double) * (size_t)b->s->K);
    double x1 = bb - GOLDEN * (bb - a), x2 = a + GOLDEN * (bb - a), p1, p2;
    Tc[k] = x1; p1 = box_payload(b, Tc, &fss[seen], &hs[seen]); xs[seen] = x1; ps[seen++] = p1;
    Tc[k] = x2; p2 = box_payload(b, Tc, &fss[seen], &hs[seen]); xs[seen] = x2; ps[seen++] = p2;
    for (int g = 0; g < n - 2; g++) {
        if (p1 < p2) {                          /* the minimum is in [a, x2] */
            bb = x2; x2 = x1; p2 = p1;
            x1 = bb - GOLDEN * (bb - a);
            Tc[k] = x1; p1 = box_payload(b, Tc, &fss[seen], &hs[seen]); xs[seen] = x1; ps[seen++] = p1;
        } else {                                /* in [x1, b] */
            a = x1; x1 = x2; p1 = p2;
            x2 = a + GOLDEN * (bb - a);
            Tc[k] = x2; p2 = box_payload(b, Tc, &fss[seen], &hs[seen]); xs[seen] = x2; ps[seen++] = p2;
        }
    }
    for (int q = 0; q < seen; q++)              /* in evaluation order, strictly better */
        if (ps[q] < best->P) {
            best->P = ps[q]; best->fs = fss[q]; best->holds = hs[q];
            best->T[k] = xs[q];
        }
}

/* HARP_WORST at joint i (docs/model.md §8.5, tendons.search_box_minimum, ported exactly): the
 * smallest payload found over the box [T e^{-mu_t W}, T e^{+mu_t W}] and the tensions T* that
 * attain it; 2^K (K <= 6; else 2K + 2) vertices, then one sweep of golden sections of 8
 * evaluations per tendon, then the polish: along each tendon whose T*_k is inside its box, a
 * golden section of 16 evaluations on T*_k +- GOLDEN^6 (hi_k - lo_k), clipped to the box.
 * Returns joint_payload's flags at T*. */
static int worst_joint(const Snake *s, const double *R, const double *O, const double *S, const double *weight,
                       const double *T, double *wrap, int i, Joint *j, double *pay, double *fs, double *Tbest)
{
    const int K = s->K;
    double f[3 * HARP_MAX_TENDONS], m[3 * HARP_MAX_TENDONS], GF[3], GM[3], W[HARP_MAX_TENDONS];
    double lo[HARP_MAX_TENDONS], hi[HARP_MAX_TENDONS], Tc[HARP_MAX_TENDONS], mut = s->rob[10];
    unit_wrench(s, R, O, S, weight, i, wrap, f, m, GF, GM, W);
    for (int k = 0; k < K; k++) {
        lo[k] = T[k] * exp(-1.0 * mut * W[k]);
        hi[k] = T[k] * exp(1.0 * mut * W[k]);
    }
    Box b = {s, j, f, m, GF, GM, 0};
    Best best = {Tbest, NAN, 1.0, 1};
    double cfs;
    int h;
    int count = K <= WORST_VERTEX_TENDONS ? 1 << K : 2 * K + 2;
    for (int v = 0; v < count; v++) {                 /* 1. the vertices, in their fixed order */
        for (int k = 0; k < K; k++) {
            int up;
            if (K <= WORST_VERTEX_TENDONS) up = (v >> k) & 1;
            else if (v < 2) up = v;
            else if (v < 2 + K) up = k == v - 2;
            else up = k != v - 2 - K;
            Tc[k] = up ? hi[k] : lo[k];
        }
        double p = box_payload(&b, Tc, &cfs, &h);
        if (v == 0 || p < best.P) {                     /* the first smallest */
            best.P = p; best.fs = cfs; best.holds = h;
            memcpy(Tbest, Tc, sizeof(double) * (size_t)K);
        }
    }
    for (int sweep = 0; sweep < WORST_SWEEPS; sweep++)     /* 2. coordinate-wise golden sections */
        for (int k = 0; k < K; k++)
            if (hi[k] > lo[k]) golden_section(&b, k, lo[k], hi[k], WORST_GOLDEN, &best);
    double half = 1.0;                                     /* 3. the polish: tendons.polish_half_width */
    for (int g = 0; g < WORST_GOLDEN - 2; g++) half *= GOLDEN;
    for (int k = 0; k < K; k++)
        if (Tbest[k] > lo[k] && Tbest[k] < hi[k]) {
            double w = half * (hi[k] - lo[k]);
            golden_section(&b, k, fmax(lo[k], Tbest[k] - w), fmin(hi[k], Tbest[k] + w), POLISH_GOLDEN, &best);
        }
    *pay = best.P;
    *fs = best.fs;
    if (b.flags) return FLAG_NUMPY;
    return best.holds ? FLAG_HOLDS : 0;
}

/* The snake's payloads; work: WORK_PER_LINK (n + 1) doubles. phi, theta: n; T: K; u: unit. */
/* tendon k's entry A into link i0 + q and its segment seg from link i0 - 1 + q's exit, in
 * tendon_block's arrays (the sums of snake_core's loop, in its order) */
static ALWAYS_INLINE void block_segment(double (*restrict Rs)[JOINT_BLOCK + 1], double (*restrict Os)[JOINT_BLOCK + 1],
                                        int q, double P1, double P2, double d, double *A, double *seg)
{
    for (int a = 0; a < 3; a++) {
        double y = Rs[3 * a + 1][q + 1] * P1, z = Rs[3 * a + 2][q + 1] * P2;
        double yp = Rs[3 * a + 1][q] * P1, zp = Rs[3 * a + 2][q] * P2;
        A[a] = Os[a][q + 1] + (Rs[3 * a][q + 1] * 0.0 + y + z);
        seg[a] = (Os[a][q] + (Rs[3 * a][q] * d + yp + zp)) - A[a];
    }
}

/* the tendon part of the wrenches of links i0 .. i0 + m - 1, in structure of arrays: Rs[a][q],
 * Os[a][q] the frames of links i0 - 1 + q (q = 0..m); F[a][q], M[a][q] the sums over the tendons;
 * Tq[k][q] the segment tensions. Without tendon friction (wrap NULL) T_k; with it (docs/model.md
 * §8), the turns at link i-1's exit and link i's entry (vectorised, turn_angle), the wraps
 * W_{k,i} carried in wrap[k] from block to block (summed in joint order), and
 * T_k exp(sm W_{k,i}), sm = sigma mu_t. Each tendon's entry A, its segment from link i-1's exit
 * and its force and moment as in snake_core's loop (link i-1's exit from its own frame, as
 * snake_core carries it), summed in tendon order, so bit for bit snake_core's. */
#if HARP_CLONES
__attribute__((target_clones("avx2", "default")))
#endif
static void tendon_block(int m, int K, const double *p1, const double *p2, double d, const double *T, double sm,
                         double *wrap, double (*restrict Rs)[JOINT_BLOCK + 1], double (*restrict Os)[JOINT_BLOCK + 1],
                         double (*restrict F)[JOINT_BLOCK], double (*restrict M)[JOINT_BLOCK],
                         double (*restrict Tq)[JOINT_BLOCK])
{
    for (int q = 0; q < m; q++)
        for (int a = 0; a < 3; a++) F[a][q] = M[a][q] = 0.0;
    for (int k = 0; k < K; k++) {
        const double P1 = p1[k], P2 = p2[k], Tk = T[k];
        double *Tk_q = Tq[k];
        if (wrap) {
            double out_t[JOINT_BLOCK], in_t[JOINT_BLOCK];
            for (int q = 0; q < m; q++) {
                double A[3], sgm[3], xp[3], xi[3];
                block_segment(Rs, Os, q, P1, P2, d, A, sgm);
                for (int a = 0; a < 3; a++) {
                    sgm[a] = -sgm[a];
                    xp[a] = Rs[3 * a][q];
                    xi[a] = Rs[3 * a][q + 1];
                }
                out_t[q] = turn_angle(xp, sgm);
                in_t[q] = turn_angle(sgm, xi);
            }
            double w = wrap[k];
            for (int q = 0; q < m; q++) {
                w += out_t[q] + in_t[q];
                Tk_q[q] = w - in_t[q];
            }
            wrap[k] = w;
            for (int q = 0; q < m; q++) Tk_q[q] = Tk * exp(sm * Tk_q[q]);
        } else {
            for (int q = 0; q < m; q++) Tk_q[q] = Tk;
        }
        for (int q = 0; q < m; q++) {
            double A[3], seg[3], tau[3], arm[3], mo[3], Tkq = Tk_q[q];
            block_segment(Rs, Os, q, P1, P2, d, A, seg);
            double len = sqrt(seg[0] * seg[0] + seg[1] * seg[1] + seg[2] * seg[2]);
            for (int a = 0; a < 3; a++) {
                tau[a] = Tkq * seg[a] / len;
                arm[a] = A[a] - Os[a][q];
            }
            mo[0] = arm[1] * tau[2] - arm[2] * tau[1];
            mo[1] = arm[2] * tau[0] - arm[0] * tau[2];
            mo[2] = arm[0] * tau[1] - arm[1] * tau[0];
            for (int a = 0; a < 3; a++) {
                F[a][q] += tau[a];
                M[a][q] += mo[a];
            }
        }
    }
}

static void snake_core(const Snake *s, const double *phi, const double *theta, const double *T,
                       const double *u, const double *g, const double *point, double *work, Out *out)
{
    const int n = s->n, K = s->K;
    const double *rob = s->rob;
    double L = rob[0], r = rob[1], d = rob[2], ro = rob[3], mass = rob[6], mut = rob[10];
    const double *com = rob + 7, *ca = rob + ROBOT_FIXED, *sa = rob + ROBOT_FIXED + K;
    double *R = work, *O = work + 9 * (n + 1), *S = work + 12 * (n + 1), *F0s = work + 15 * (n + 1),
           *M0s = work + 18 * (n + 1);
    frames(n, L, phi, theta, R, 0, O);
    if (mut != 0.0 && !capstan_ok(s, R, O)) {           /* refused: nothing computed */
        out->capstan = out->flagged = 1;
        out->weakest = -1;
        if (out->flags) memset(out->flags, FLAG_NUMPY, (size_t)n);
        return;
    }
    double P[3], weight[3];
    const int kl = s->load_link > 0 ? s->load_link : n;   /* the payload's link (docs/model.md §3.1) */
    const double *Rn = R + 9 * kl;
    for (int a = 0; a < 3; a++) {
        P[a] = O[3 * kl + a] + (Rn[3 * a] * point[0] + Rn[3 * a + 1] * point[1] + Rn[3 * a + 2] * point[2]);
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
    double FF_max = 0.0, MM_max = 0.0, wrap[HARP_MAX_TENDONS];  /* the largest |F0|^2, |M0|^2 */
    int friction = mut != 0.0, worst = friction && s->state == HARP_WORST;
    double sigma = s->state == HARP_RELEASED ? 1.0 : -1.0;  /* HARP_WORST: the pulled wrench first */
    /* each link's channel points, once: entry p_{j,k} = O_j + R_j (0, r cos a_k, r sin a_k) and
     * exit p'_{j,k} = p_{j,k} + d x_j (eqs. 1-2); exit[k] holds link i-1's */
    double p1[HARP_MAX_TENDONS], p2[HARP_MAX_TENDONS], exit_[HARP_MAX_TENDONS][3];
    for (int k = 0; k < K; k++) {
        wrap[k] = 0.0;
        p1[k] = r * ca[k];
        p2[k] = r * sa[k];
        exit_[k][0] = 0.0 + (1.0 * d + 0.0 * p1[k] + 0.0 * p2[k]);   /* link 0: the world frame */
        exit_[k][1] = 0.0 + (0.0 * d + 1.0 * p1[k] + 0.0 * p2[k]);
        exit_[k][2] = 0.0 + (0.0 * d + 0.0 * p1[k] + 1.0 * p2[k]);
    }
    double Fb[3][JOINT_BLOCK], Mb[3][JOINT_BLOCK], Tb[HARP_MAX_TENDONS][JOINT_BLOCK];
    const int tblock = !s->one_by_one, jblock = !worst && !s->one_by_one;
    for (int i = 1; i <= n; i++) {
        const double *Ri = R + 9 * i, *Rp = R + 9 * (i - 1), *Oi = O + 3 * i, *c = O + 3 * (i - 1);
        double *F0 = F0s + 3 * (i - 1), *M0 = M0s + 3 * (i - 1);
        double F[3] = {0, 0, 0}, M[3] = {0, 0, 0};
        if (tblock && (i - 1) % JOINT_BLOCK == 0) {      /* the next block's tendon wrenches */
            double Rs[9][JOINT_BLOCK + 1], Os[3][JOINT_BLOCK + 1];
            int m = n - i + 1 < JOINT_BLOCK ? n - i + 1 : JOINT_BLOCK;
            for (int q = 0; q <= m; q++)
                for (int a = 0; a < 9; a++) {
                    Rs[a][q] = R[9 * (i - 1 + q) + a];
                    if (a < 3) Os[a][q] = O[3 * (i - 1 + q) + a];
                }
            tendon_block(m, K, p1, p2, d, T, sigma * mut, friction ? wrap : NULL, Rs, Os, Fb, Mb, Tb);
        }
        if (tblock) {
            int q = (i - 1) % JOINT_BLOCK;
            for (int a = 0; a < 3; a++) {
                F[a] = Fb[a][q];
                M[a] = Mb[a][q];
            }
            if (out->tensions && !worst)
                for (int k = 0; k < K; k++) out->tensions[(size_t)(i - 1) * K + k] = Tb[k][q];
        }
        for (int k = 0; k < K && !tblock; k++) {
            double A[3], seg[3], tau[3], arm[3], mo[3], Tk = T[k];
            for (int a = 0; a < 3; a++) {                 /* as to_world sums R p: in this order */
                double y = Ri[3 * a + 1] * p1[k], z = Ri[3 * a + 2] * p2[k];
                A[a] = Oi[a] + (Ri[3 * a] * 0.0 + y + z);
                seg[a] = exit_[k][a] - A[a];
                exit_[k][a] = Oi[a] + (Ri[3 * a] * d + y + z);
            }
            if (friction) {                                 /* W_{k,i}: turns from the base */
                double out_turn, in_turn;
                turns(Ri, Rp, seg, &out_turn, &in_turn);
                wrap[k] += out_turn + in_turn;
                Tk = T[k] * exp(sigma * mut * (wrap[k] - in_turn));
            }
            if (out->tensions && !worst) out->tensions[(i - 1) * K + k] = Tk;
            double len = norm3(seg);
            for (int a = 0; a < 3; a++) {
                tau[a] = Tk * seg[a] / len;
                arm[a] = A[a] - c[a];
                F[a] += tau[a];
            }
            cross3(arm, tau, mo);
            for (int a = 0; a < 3; a++) M[a] += mo[a];
        }
        double count = (double)(n - i + 1), arm[3], mo[3];
        for (int a = 0; a < 3; a++) {
            F0[a] = F[a] + count * weight[a];
            arm[a] = S[3 * i + a] - count * c[a];
        }
        cross3(arm, weight, mo);
        for (int a = 0; a < 3; a++) M0[a] = M[a] + mo[a];
        if (s->nloads) add_known_loads(s, R, O, i - 1, F0, M0);
        FF_max = maxp(FF_max, dot3(F0, F0));
        MM_max = maxp(MM_max, dot3(M0, M0));
    }
    if (s->tensions_only && !worst) return;              /* the tensions are written: done */
    /* the reference, max over the joints of max(|F0|, |M0| / ro): sqrt and / ro are monotone
     * (correctly rounded), so taken after the max, the same number with two roots per snake */
    double ref = maxp(sqrt(FF_max), sqrt(MM_max) / ro);
    double best = INFINITY, weakest_fs = 1.0, Tstar[HARP_MAX_TENDONS], Tweak[HARP_MAX_TENDONS];
    int weakest = -1, flagged = 0, holds = 1;
    for (int k = 0; k < K; k++) wrap[k] = 0.0;
    double h0[JOINT_BLOCK];
    double Pb[NPOLYD][JOINT_BLOCK];
    Poly Pq[JOINT_BLOCK];
    double Zb[NROOTS][JOINT_BLOCK], Zq[JOINT_BLOCK][NROOTS];
    for (int i = 0; i < n; i++) {
        Joint j;
        double e[3], M1[3], fs, pay = NAN;
        if (jblock && i % JOINT_BLOCK == 0) {            /* the next block's first stages */
            double bF0[3][JOINT_BLOCK], bF1[3][JOINT_BLOCK], bM0[3][JOINT_BLOCK], bM1[3][JOINT_BLOCK];
            double bE[3][JOINT_BLOCK];
            int m = n - i < JOINT_BLOCK ? n - i : JOINT_BLOCK;
            for (int q = 0; q < m; q++) {
                joint_at(s, R, O, P, u, F0s + 3 * (i + q), M0s + 3 * (i + q), i + q, ref, &j, e, M1);
                for (int a = 0; a < 3; a++) {
                    bF0[a][q] = j.F0[a]; bF1[a][q] = j.F1[a]; bM0[a][q] = j.M0[a]; bM1[a][q] = M1[a];
                    bE[a][q] = e[a];
                }
            }
            holds_unloaded(m, bF0, bF1, bM0, bM1, bE, j.ro, j.rc, j.mu, h0);
            build_poly_block(m, bF0, bF1, bM0, bM1, bE, ref, j.ro, j.rc, j.mu, s->load_cap, Pb);
            quartic_block(m, Pb, Zb);
            quadratics_block(m, Pb, Zb);
            for (int q = 0; q < m; q++) {
                poly_load(Pb, q, Pq + q);
                for (int k = 0; k < NROOTS; k++) Zq[q][k] = Zb[k][q];
            }
        }
        joint_at(s, R, O, P, u, F0s + 3 * i, M0s + 3 * i, i, ref, &j, e, M1);
        int fl;
        if (worst) {                                     /* the box search; F0, M0 at T* */
            fl = worst_joint(s, R, O, S, weight, T, wrap, i, &j, &pay, &fs, Tstar);
            if (out->tensions) memcpy(out->tensions + (size_t)i * K, Tstar, sizeof(double) * (size_t)K);
        } else if (jblock) {
            fl = joint_payload_at(&j, s->load_cap, Pq + i % JOINT_BLOCK, h0[i % JOINT_BLOCK] != 0.0, Zq[i % JOINT_BLOCK],
                                  &pay, &fs);
        } else {
            fl = joint_payload(&j, s->load_cap, &pay, &fs);
        }
        if (out->wrench) {
            double *w = out->wrench + NWRENCH * i, F0w[3], M0w[3];
            if (worst) {                                 /* the wrench at this joint's T* */
                worst_wrench(s, R, O, S, weight, Tstar, i, F0w, M0w);
                j.F0 = F0w;
                j.M0 = M0w;
            }
            memcpy(w, j.F0, 3 * sizeof(double));
            memcpy(w + 3, j.F1, 3 * sizeof(double));
            memcpy(w + 6, j.M0, 3 * sizeof(double));
            memcpy(w + 9, M1, 3 * sizeof(double));
            memcpy(w + 12, R + 9 * i, 9 * sizeof(double));
            w[21] = ref;
        }
        if (out->flags) out->flags[i] = (unsigned char)fl;
        if (fl & FLAG_NUMPY) { flagged = 1; pay = NAN; }
        else if (pay < best) {
            best = pay; weakest = i; weakest_fs = fs; holds = (fl & FLAG_HOLDS) != 0;
            if (worst) memcpy(Tweak, Tstar, sizeof(double) * (size_t)K);
        }
        out->per_link[i] = pay;
    }
    out->flagged = flagged;
    out->weakest = flagged ? -1 : weakest;
    out->holds = holds;
    out->binding = NO_BINDING;
    if (!flagged && weakest >= 0 && isfinite(best)) {
        Joint j;
        double e[3], M1[3];
        double F0w[3], M0w[3];
        joint_at(s, R, O, P, u, F0s + 3 * weakest, M0s + 3 * weakest, weakest, ref, &j, e, M1);
        if (worst) {                                     /* the wrench at the weakest joint's T* */
            worst_wrench(s, R, O, S, weight, Tweak, weakest, F0w, M0w);
            j.F0 = F0w;
            j.M0 = M0w;
        }
        out->binding = binding_at(&j, best, weakest_fs);
    }
}

/* -- the public API --------------------------------------------------------------------------- */
void harp_robot_default(harp_robot *robot, int links, int tendons)
{
    if (!robot) return;
    memset(robot, 0, sizeof *robot);
    robot->links = links;
    robot->tendons = tendons;
    robot->link_length = 8.5e-3;
    robot->tendon_radius = 4.95e-3;
    robot->channel_length = 6.0e-3;
    robot->contact_radius = 6.35e-3;
    robot->ring_radius = 5.0e-3;
    robot->friction = 0.58;
    robot->link_mass = 1.0e-3;
    robot->tendon_friction = 0.0;
    robot->com[0] = -robot->link_length / 2;
    robot->max_bend = INFINITY;
    int K = tendons > 0 && tendons <= HARP_MAX_TENDONS ? tendons : 0;
    for (int k = 0; k < K; k++)                       /* -90 deg + k 360/K: (-90, 30, 150) for 3 */
        robot->tendon_angles[k] = (-90.0 + k * 360.0 / K) * (M_PI_HARP / 180.0);
}

void harp_load_default(harp_load *load)
{
    if (!load) return;
    memset(load, 0, sizeof *load);
    load->direction[2] = -1.0;
    load->gravity[2] = -9.81;
    load->tendon_state = HARP_PULLED;
    load->load_cap = 1e3;
}

static const char *const messages[] = {
    "ok",
    "a NULL argument (robot, load, phi, theta, tensions or out)",
    "robot.links: must be a whole number in [1, 1000]",
    "robot.tendons: must be a whole number in [3, 64] (in [1, 64] with tendon_radius 0)",
    "robot.link_length: must be finite, >= 1e-9 m and <= 1e12 m",
    "robot.tendon_radius: must be 0 (on the axis) or finite, >= 1e-9 m and <= 1e12 m",
    "robot.channel_length: must be finite, >= 1e-9 m and <= 1e12 m",
    "robot.contact_radius: must be finite, >= 1e-9 m and <= 1e12 m",
    "robot.ring_radius: must be finite, >= 1e-9 m and <= 1e12 m",
    "robot.channel_length: must be < link_length: the free tendon segment between links would have no length",
    "robot.friction: must be finite, > 0 and <= 1e12",
    "robot.link_mass: must be finite, >= 0 and <= 1e12",
    "robot.tendon_friction: must be finite, >= 0 and <= 2 (HARP_MAX_TENDON_FRICTION)",
    "robot.com: must be finite, each <= 1e12 m",
    "robot.tendon_angles: must be finite, each <= 1e12 deg",
    "robot.tendon_angles: two tendons at the same angle",
    "load.direction: must be finite, each <= 1e12",
    "load.direction: must not be the zero vector",
    "load.point: must be finite, each <= 1e12 m",
    "load.gravity: must be finite, each <= 1e12 m/s^2",
    "load.tendon_state: must be HARP_PULLED, HARP_RELEASED or HARP_WORST",
    "load.load_cap: must be > 0 and <= 1e6",
    "phi: must be finite, each within 1e6 rad",
    "theta: must be finite, each within 1e6 rad",
    "phi: a joint bends beyond robot.max_bend",
    "tensions: must be finite, >= 0 and <= 1e12 N",
    "robot.max_bend: must be > 0 (INFINITY: no limit)",
    "internal: an intermediate was not finite",
    "robot.tendon_friction: a capstan exponent mu_t W_{k,i} of the shape is beyond HARP_MAX_CAPSTAN_EXPONENT (20)",
    "load_link: must be 0 (the distal link) or in [1, robot.links]",
    "nloads: must be in [0, HARP_MAX_LOADS], with loads not NULL when > 0",
    "loads[].link: must be in [1, robot.links]",
    "loads[].point, .force, .moment: must be finite, each <= 1e12",
};

const char *harp_strerror(int code)
{
    const int count = (int)(sizeof messages / sizeof messages[0]);
    if (code > 0 || code <= -count) return "unknown harp_payload code";   /* before -code: INT_MIN */
    return messages[-code];
}

static inline int bounded(double x) { return fabs(x) <= HARP_MAX_MAGNITUDE; }   /* NaN: 0 */

static int length_ok(double x) { return x >= HARP_MIN_LENGTH && x <= HARP_MAX_MAGNITUDE; }

int harp_check(const harp_robot *rb, const harp_load *ld)
{
    if (!rb || !ld) return HARP_ENULL;
    if (!(rb->links >= 1 && rb->links <= HARP_MAX_LINKS)) return HARP_ELINKS;
    const int axial = rb->tendon_radius == 0.0;   /* tendons on the axis (an inner snake's): from 1 */
    if (!(rb->tendons >= (axial ? 1 : 3) && rb->tendons <= HARP_MAX_TENDONS)) return HARP_ETENDONS;
    if (!length_ok(rb->link_length)) return HARP_ELINK_LENGTH;
    if (!axial && !length_ok(rb->tendon_radius)) return HARP_ETENDON_RADIUS;
    if (!length_ok(rb->channel_length)) return HARP_ECHANNEL_LENGTH;
    if (!length_ok(rb->contact_radius)) return HARP_ECONTACT_RADIUS;
    if (!length_ok(rb->ring_radius)) return HARP_ERING_RADIUS;
    if (!(rb->channel_length < rb->link_length)) return HARP_ECHANNEL_TOO_LONG;
    if (!(rb->friction > 0 && rb->friction <= HARP_MAX_MAGNITUDE)) return HARP_EFRICTION;
    if (!(rb->link_mass >= 0 && rb->link_mass <= HARP_MAX_MAGNITUDE)) return HARP_ELINK_MASS;
    if (!(rb->tendon_friction >= 0 && rb->tendon_friction <= HARP_MAX_TENDON_FRICTION)) return HARP_ETENDON_FRICTION;
    for (int a = 0; a < 3; a++)
        if (!bounded(rb->com[a])) return HARP_ECOM;
    if (!(rb->max_bend > 0)) return HARP_EMAX_BEND;                 /* INFINITY passes */
    double deg[HARP_MAX_TENDONS];
    int K = rb->tendons;
    for (int k = 0; k < K; k++) {                /* as coincident_tendons: sorted mod 360 deg */
        double x = rb->tendon_angles[k] * (180.0 / M_PI_HARP);
        if (!bounded(x)) return HARP_ETENDON_ANGLES;
        x = fmod(x, 360.0);
        if (x < 0) x += 360.0;
        if (x >= 360.0) x -= 360.0;
        deg[k] = x;
    }
    sort(deg, K);
    for (int k = 1; k < K; k++)
        if (deg[k] - deg[k - 1] < 1e-9) return HARP_ECOINCIDENT;
    if ((deg[0] + 360.0) - deg[K - 1] < 1e-9) return HARP_ECOINCIDENT;   /* across 0/360 deg */
    for (int a = 0; a < 3; a++) {
        if (!bounded(ld->direction[a])) return HARP_EDIRECTION;
        if (!bounded(ld->point[a])) return HARP_EPOINT;
        if (!bounded(ld->gravity[a])) return HARP_EGRAVITY;
    }
    if (!(norm3(ld->direction) > 1e-12)) return HARP_EZERO_DIRECTION;
    if (ld->tendon_state != HARP_PULLED && ld->tendon_state != HARP_RELEASED && ld->tendon_state != HARP_WORST)
        return HARP_ETENDON_STATE;
    if (!(ld->load_cap > 0 && ld->load_cap <= HARP_MAX_LOAD_CAP)) return HARP_ELOAD_CAP;
    return HARP_OK;
}

/* phi, theta, tensions of one snake (0 or a negative code) */
static int check_shape(int n, int K, double max_bend, const double *phi, const double *theta, const double *T)
{
    for (int i = 0; i < n; i++) {
        if (!(fabs(phi[i]) <= HARP_MAX_ANGLE)) return HARP_EPHI;
        if (!(fabs(theta[i]) <= HARP_MAX_ANGLE)) return HARP_ETHETA;
    }
    if (max_bend < INFINITY)                      /* as payload_batch: to 1e-12 relative */
        for (int i = 0; i < n; i++)
            if (fabs(phi[i]) > max_bend * (1 + 1e-12)) return HARP_EBEND;
    for (int k = 0; k < K; k++)
        if (!(T[k] >= 0 && T[k] <= HARP_MAX_MAGNITUDE)) return HARP_ETENSIONS;
    return HARP_OK;
}

/* the robot row of snake_core (ROBOT_FIXED + 2K doubles) */
static void robot_row(const harp_robot *rb, double *row)
{
    const int K = rb->tendons;
    double head[ROBOT_FIXED] = {rb->link_length, rb->tendon_radius, rb->channel_length, rb->contact_radius,
                                rb->ring_radius, rb->friction, rb->link_mass, rb->com[0], rb->com[1],
                                rb->com[2], rb->tendon_friction};
    memcpy(row, head, sizeof head);
    for (int k = 0; k < K; k++) {
        row[ROBOT_FIXED + k] = cos(rb->tendon_angles[k]);
        row[ROBOT_FIXED + K + k] = sin(rb->tendon_angles[k]);
    }
}

/* HARP_UNBOUNDED, or the constraint that binds at the payload; at a payload of 0 (the joint
 * slips unloaded) the one that fails at F = 0, as Python's binding (and the JSON's) says */
static int public_binding(const Out *o, double payload)
{
    if (!isfinite(payload)) return HARP_UNBOUNDED;
    return o->binding;
}

int harp_payload(const harp_robot *robot, const harp_load *load, const double *phi, const double *theta,
                 const double *tensions, harp_result *out)
{
    return harp_payload_loads(robot, load, 0, NULL, 0, phi, theta, tensions, out);
}

/* the known loads packed for snake_core (LOAD_DOUBLES each), checked (0 or a code) */
static int pack_loads(int n, int load_link, const harp_point_load *loads, int nloads, double *packed)
{
    if (!(load_link >= 0 && load_link <= n)) return HARP_ELOAD_LINK;
    if (nloads < 0 || nloads > HARP_MAX_LOADS || (nloads > 0 && !loads)) return HARP_ENLOADS;
    for (int l = 0; l < nloads; l++) {
        const harp_point_load *p = loads + l;
        double *q = packed + LOAD_DOUBLES * l;
        if (!(p->link >= 1 && p->link <= n)) return HARP_ELOADS_LINK;
        q[0] = (double)p->link;
        for (int a = 0; a < 3; a++) {
            if (!bounded(p->point[a]) || !bounded(p->force[a]) || !bounded(p->moment[a])) return HARP_ELOADS_VALUE;
            q[1 + a] = p->point[a];
            q[4 + a] = p->force[a];
            q[7 + a] = p->moment[a];
        }
    }
    return HARP_OK;
}

int harp_payload_loads(const harp_robot *robot, const harp_load *load, int load_link, const harp_point_load *loads,
                       int nloads, const double *phi, const double *theta, const double *tensions, harp_result *out)
{
    if (!phi || !theta || !tensions || !out) return HARP_ENULL;
    int rc = harp_check(robot, load);
    if (rc) return rc;
    const int n = robot->links, K = robot->tendons;
    double packed[LOAD_DOUBLES * HARP_MAX_LOADS];
    rc = pack_loads(n, load_link, loads, nloads, packed);
    if (rc) return rc;
    rc = check_shape(n, K, robot->max_bend, phi, theta, tensions);
    if (rc) return rc;
    double row[ROBOT_FIXED + 2 * HARP_MAX_TENDONS], u[3], nu = norm3(load->direction);
    double work[WORK_PER_LINK * (HARP_MAX_LINKS + 1)], per[HARP_MAX_LINKS];
    for (int a = 0; a < 3; a++) u[a] = load->direction[a] / nu;
    robot_row(robot, row);
    /* out, and the arrays it points to, are written only once the answer is known to be whole:
     * the payloads into `per` first; the tensions (n K doubles, too many for the stack) by a
     * second pass, the kinematics alone in HARP_PULLED and HARP_RELEASED (the box search again
     * in HARP_WORST) */
    Snake s = {row, n, K, load->tendon_state, load->load_cap, 0, load_link, nloads, packed, 0};
    Out o = {per, NULL, NULL, NULL, -1, NO_BINDING, 1, 0, 0};
    snake_core(&s, phi, theta, tensions, u, load->gravity, load->point, work, &o);
    if (o.capstan) return HARP_ECAPSTAN;               /* refused before anything was written */
    if (o.flagged) return HARP_ENUMERIC;
    if (out->tendon_tensions) {
        Out t = {per, NULL, out->tendon_tensions, NULL, -1, NO_BINDING, 1, 0, 0};   /* per: the same again */
        s.tensions_only = 1;
        snake_core(&s, phi, theta, tensions, u, load->gravity, load->point, work, &t);
    }
    double best = o.weakest >= 0 ? per[o.weakest] : INFINITY;
    if (out->per_link) memcpy(out->per_link, per, sizeof(double) * (size_t)n);
    out->payload = best;
    out->weakest_link = isfinite(best) ? o.weakest + 1 : 0;
    out->binding = public_binding(&o, best);
    return HARP_OK;
}

int harp_link_origins(const harp_robot *robot, const double *phi, const double *theta, double *origins)
{
    if (!robot || !phi || !theta || !origins) return HARP_ENULL;
    if (!(robot->links >= 1 && robot->links <= HARP_MAX_LINKS)) return HARP_ELINKS;
    if (!length_ok(robot->link_length)) return HARP_ELINK_LENGTH;
    int rc = check_shape(robot->links, 0, INFINITY, phi, theta, NULL);
    if (rc) return rc;
    double R[18];
    frames(robot->links, robot->link_length, phi, theta, R, 1, origins);
    return HARP_OK;
}

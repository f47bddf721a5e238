/* harp_payload.h: the exact closed-form payload of a HARP snake robot, in C99 with libm only.
 *
 * The closed form of harp_nlp (docs/model.md §2-6 and §8): forward kinematics (eqs. 1-5), the
 * joint wrenches (eqs. 6-11, corrected), the contact model (eqs. 12-16) and the exact payload
 * of every joint, with the constraint that binds at the weakest one. The numpy code of
 * harp_nlp is the statement of record; this library agrees with it per link to 1e-10
 * (relative), and harp_nlp's own compiled kernel is a thin wrapper over this file.
 *
 * Thread-safe (no globals, no static state), no allocation: harp_payload uses a fixed
 * workspace on the stack (21 doubles per link, about 170 KB at HARP_MAX_LINKS, and about 40 KB
 * for the structure-of-arrays block of 32 joints). SI units,
 * angles in rad. Every input is checked: bad input returns a negative code (harp_strerror
 * names the field); nothing aborts or reads beyond the arrays it was given.
 *
 *   harp_robot r; harp_robot_default(&r, 20, 3);
 *   harp_load l;  harp_load_default(&l);
 *   double per_link[20];
 *   harp_result out = {0}; out.per_link = per_link;
 *   int rc = harp_payload(&r, &l, phi, theta, tensions, &out);   // phi, theta: links; tensions: tendons
 *   harp_point_load cable = {12, {0, 0, 0}, {0, 0, -0.3}, {0, 0, 0}};   // 0.3 N down on link 12
 *   rc = harp_payload_loads(&r, &l, 0, &cable, 1, phi, theta, tensions, &out);  // payload at the tip
 *   if (rc < 0) fprintf(stderr, "%s\n", harp_strerror(rc));
 *
 * Compile with the flags of harp_nlp's own build (without the last two it runs at half speed:
 * math errno and FP traps keep sqrt a call and the block loops from vectorising; never
 * -ffast-math, which this library refuses):
 *   INC=$(python -c "import harp_nlp; print(harp_nlp.c_include())")
 *   cc -std=c99 -O3 -fno-math-errno -fno-trapping-math -I"$INC" app.c "$INC/harp_payload.c" -lm
 * or with CMake: add_subdirectory("$INC" harp_payload) or, after cmake -S "$INC" -B build &&
 * cmake --install build, find_package(harp_payload), then link harp_payload::harp_payload
 * (the target carries the flags; docs/guide/c-library.md).
 */
#ifndef HARP_PAYLOAD_H
#define HARP_PAYLOAD_H

#ifdef __cplusplus
extern "C" {
#endif

#define HARP_MAX_TENDONS 64      /* harp_nlp.limits.MAX_TENDONS */
#define HARP_MAX_LINKS 1000      /* harp_nlp.limits.MAX_LINKS */
#define HARP_MAX_MAGNITUDE 1e12  /* |any input| (SI units), as harp_nlp's problem files */
#define HARP_MAX_ANGLE 1e6       /* |phi_i|, |theta_i|, rad (harp_nlp.model.shapes.MAX_ANGLE) */
#define HARP_MIN_LENGTH 1e-9     /* m: every length at least this */
#define HARP_MAX_LOAD_CAP 1e6    /* load.load_cap at most this (harp_nlp.limits.MAX_LOAD_CAP) */
#define HARP_MAX_TENDON_FRICTION 2.0     /* mu_t (harp_nlp.limits.MAX_TENDON_FRICTION) */
#define HARP_MAX_CAPSTAN_EXPONENT 20.0   /* mu_t W_{k,i} (harp_nlp.limits.MAX_CAPSTAN_EXPONENT):
                                            a tension ratio e^20 = 4.9e8 along one tendon */
#define HARP_MAX_LOADS 64        /* known point loads of one call (harp_nlp.limits.MAX_LOADS) */

/* tendon states (docs/model.md §8): the segment tensions T_k exp(sigma mu_t W_{k,i}) */
enum { HARP_PULLED = 0, HARP_RELEASED = 1, HARP_WORST = 2 };

/* what binds at the weakest joint (harp_result.binding) */
enum {
    HARP_FORCE_SLIP = 0,       /* the contact slides: F_f = mu_f F_N */
    HARP_TORSION_SLIP = 1,     /* the contact twists: |M_t| = mu_m F_N */
    HARP_LIFT_OFF = 2,         /* the joint opens (F_N = 0) or the contact reaches the rim */
    HARP_SLIPS_UNLOADED = 3,   /* no longer returned (issue 22): a joint that slips without any
                                  load has payload 0, and binding names the constraint that fails
                                  at F = 0, as harp_nlp's "binding" does (its "status" is
                                  "slips unloaded"); kept so that old code compiles */
    HARP_UNBOUNDED = 4         /* no joint slips up to load_cap times its own wrench (harp_nlp:
                                  status "unbounded", binding null) */
};

/* return codes: 0, or one of these (harp_strerror says which field, and why) */
enum {
    HARP_OK = 0,
    HARP_ENULL = -1,               /* a NULL robot, load, phi, theta, tensions or out */
    HARP_ELINKS = -2,              /* robot.links not in [1, HARP_MAX_LINKS] */
    HARP_ETENDONS = -3,            /* robot.tendons not in [3, HARP_MAX_TENDONS] ([1, ..] at radius 0) */
    HARP_ELINK_LENGTH = -4,        /* a length not finite, below HARP_MIN_LENGTH or beyond 1e12 */
    HARP_ETENDON_RADIUS = -5,      /* as a length, or 0: the tendons on the axis */
    HARP_ECHANNEL_LENGTH = -6,
    HARP_ECONTACT_RADIUS = -7,
    HARP_ERING_RADIUS = -8,
    HARP_ECHANNEL_TOO_LONG = -9,   /* channel_length >= link_length */
    HARP_EFRICTION = -10,          /* friction not finite and > 0 */
    HARP_ELINK_MASS = -11,         /* link_mass not finite and >= 0 */
    HARP_ETENDON_FRICTION = -12,   /* tendon_friction not in [0, HARP_MAX_TENDON_FRICTION] */
    HARP_ECOM = -13,               /* com not finite */
    HARP_ETENDON_ANGLES = -14,     /* a tendon angle not finite */
    HARP_ECOINCIDENT = -15,        /* two tendons at the same angle (to 1e-9 deg) */
    HARP_EDIRECTION = -16,         /* load.direction not finite */
    HARP_EZERO_DIRECTION = -17,    /* load.direction of length <= 1e-12 */
    HARP_EPOINT = -18,             /* load.point not finite */
    HARP_EGRAVITY = -19,           /* load.gravity not finite */
    HARP_ETENDON_STATE = -20,      /* load.tendon_state not HARP_PULLED, _RELEASED or _WORST */
    HARP_ELOAD_CAP = -21,          /* load.load_cap not > 0 and <= HARP_MAX_LOAD_CAP */
    HARP_EPHI = -22,               /* a phi_i not finite or beyond HARP_MAX_ANGLE */
    HARP_ETHETA = -23,             /* a theta_i not finite or beyond HARP_MAX_ANGLE */
    HARP_EBEND = -24,              /* a |phi_i| beyond robot.max_bend (the joint limit) */
    HARP_ETENSIONS = -25,          /* a tension not finite, negative or beyond 1e12 */
    HARP_EMAX_BEND = -26,          /* robot.max_bend not > 0 (INFINITY: no limit) */
    HARP_ENUMERIC = -27,           /* an intermediate not finite (not reached by checked input) */
    HARP_ECAPSTAN = -28,           /* a mu_t W_{k,i} of the shape beyond HARP_MAX_CAPSTAN_EXPONENT
                                      (checked before exp is taken; out is left as it was) */
    HARP_ELOAD_LINK = -29,         /* load_link not 0 or in [1, robot.links] (harp_payload_loads) */
    HARP_ENLOADS = -30,            /* nloads not in [0, HARP_MAX_LOADS], or loads NULL with nloads > 0 */
    HARP_ELOADS_LINK = -31,        /* a loads[l].link not in [1, robot.links] */
    HARP_ELOADS_VALUE = -32        /* a loads[l].point, .force or .moment not finite or beyond 1e12 */
};

typedef struct {
    int links, tendons;             /* n, K */
    double link_length;             /* L, m, pitch between rotation centres */
    double tendon_radius;           /* r, m, eq. (1); 0: on the axis (then from 1 tendon) */
    double channel_length;          /* d, m, eq. (2), < link_length */
    double contact_radius;          /* r_o, m, the contact sphere, eq. (15) */
    double ring_radius;             /* r_c, m, the contact ring, eq. (16) */
    double friction;                /* mu_f > 0 */
    double link_mass;               /* kg per link, >= 0 */
    double tendon_friction;         /* mu_t >= 0, tendon-channel friction (docs/model.md §8) */
    double com[3];                  /* each link's centre of mass in its body frame, m */
    double tendon_angles[HARP_MAX_TENDONS];   /* a_k, rad; the first `tendons` are read */
    double max_bend;                /* joint limit on |phi_i|, rad; INFINITY: none (default) */
} harp_robot;

typedef struct {
    double direction[3];            /* the load's direction, world frame (normalised here) */
    double point[3];                /* where it acts, m, in the distal link's frame */
    double gravity[3];              /* m/s^2, world frame */
    int tendon_state;               /* HARP_PULLED (default), HARP_RELEASED or HARP_WORST */
    double load_cap;                /* explored up to load_cap x each joint's own wrench (1e3) */
} harp_load;

/* A known point load on one link (docs/model.md §3.1): it adds f and (P - c_i) x f + m to the
 * wrench of every joint i <= link (c_i = O_{i-1}, P = O_link + R_link point), nothing beyond. */
typedef struct {
    int link;                       /* 1..links */
    double point[3];                /* m, in that link's frame (as harp_load.point) */
    double force[3];                /* N, world frame */
    double moment[3];               /* N m, world frame (a pure moment; 0: none) */
} harp_point_load;

typedef struct {
    double payload;                 /* N; INFINITY when unbounded, 0 when a joint slips unloaded */
    int weakest_link;               /* 1-based; 0 when unbounded */
    int binding;                    /* HARP_FORCE_SLIP, _TORSION_SLIP, _LIFT_OFF (at payload 0: the
                                       one failing unloaded) or HARP_UNBOUNDED */
    double *per_link;               /* in: links doubles, or NULL; out: each joint's payload, N */
    double *tendon_tensions;        /* in: links x tendons doubles (row-major), or NULL; out: the
                                       segment tension of each tendon across each joint, N (in
                                       HARP_WORST, those that attain the joint's minimum) */
} harp_result;

/* The paper's prototype (docs/model.md §7) with `links` links and `tendons` tendons evenly
 * spaced from -90 deg (the default 3: -90, 30, 150 deg). Sizes are stored as given; out-of-range
 * ones are refused by harp_payload. */
void harp_robot_default(harp_robot *robot, int links, int tendons);

/* direction (0, 0, -1), point (0, 0, 0), gravity (0, 0, -9.81), HARP_PULLED, load_cap 1e3 (at
 * most HARP_MAX_LOAD_CAP) */
void harp_load_default(harp_load *load);

/* The payload of the snake in the shape (phi, theta) (links each, rad: joint i bends by phi_i
 * about the axis at theta_i, eq. 4) with base tendon tensions `tensions` (tendons, N).
 * Returns 0, or a negative code for bad input; on every nonzero code `out` and the arrays it
 * points to are left as they were (with tendon_tensions in HARP_WORST the box search runs
 * twice: the tensions are written only once the payloads are known). */
int harp_payload(const harp_robot *robot, const harp_load *load, const double *phi,
                 const double *theta, const double *tensions, harp_result *out);

/* harp_payload with the payload on link `load_link` (1..links; 0: the distal link, as harp_payload;
 * load->point is then in that link's frame) and `nloads` known point loads `loads` (at most
 * HARP_MAX_LOADS; NULL with 0). The joints beyond load_link do not feel the payload: each holds every
 * load (per_link INFINITY) or slips unloaded (0). harp_payload(r, l, ...) is
 * harp_payload_loads(r, l, 0, NULL, 0, ...). Returns 0 or a negative code (out then as it was). */
int harp_payload_loads(const harp_robot *robot, const harp_load *load, int load_link,
                       const harp_point_load *loads, int nloads, const double *phi,
                       const double *theta, const double *tensions, harp_result *out);

/* One line naming the field and what is wrong, for any code (static storage, never NULL). */
const char *harp_strerror(int code);

/* The robot and load checks of harp_payload alone (0 or a negative code). */
int harp_check(const harp_robot *robot, const harp_load *load);

/* The link origins O_0..O_n of the shape (eqs. 4-5), 3 (links + 1) doubles, world frame, m (for
 * a planner's collision checks). Reads robot->links and ->link_length only; 0 or a code. */
int harp_link_origins(const harp_robot *robot, const double *phi, const double *theta, double *origins);

#ifdef __cplusplus
}
#endif

#endif /* HARP_PAYLOAD_H */

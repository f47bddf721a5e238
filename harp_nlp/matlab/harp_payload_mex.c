/* harp_payload_mex.c: the MEX gateway of harp.payload (MATLAB and Octave) over the C library
 * harp_nlp/c/harp_payload.c (docs/guide/matlab.md). build_harp.m compiles it with the library's
 * two files, read from the installed package in place, into OUTDIR/+harp/payload.<mexext>.
 *
 *   r = harp.payload(phi, theta, tensions)               % the paper's prototype, a hanging load
 *   r = harp.payload(phi, theta, tensions, robot, load)  % structs keyed as the problem file
 *
 * phi, theta: n joint angles (rad, eq. 4); tensions: K base tendon tensions (N). robot and
 * load are 1x1 structs (or []), every field optional: robot has the problem file's robot keys
 * (links, link_length, tendon_radius, channel_length, contact_radius, ring_radius, friction,
 * link_mass, com, tendon_angles_deg, max_bend_deg, tendon_friction), load the problem file's
 * load keys and the two top-level ones that act on the load (direction, point, gravity,
 * tendon_state), and the C library's load_cap. A missing field is the C library's default
 * (harp_robot_default with n links and K tendons, harp_load_default); com defaults to
 * [-link_length/2, 0, 0] of the link_length given.
 *
 * The result r is a struct with the JSON output's words: payload (N, Inf when unbounded),
 * weakest_link (1-based, 0 when unbounded), binding ('force slip', 'torsion slip', 'lift-off'
 * or 'unbounded'; at payload 0, the constraint that fails unloaded, as the JSON's binding),
 * per_link (1 x n, N) and tendon_tensions (n x K, N).
 *
 * Errors: mexErrMsgIdAndTxt with the identifier harp:FIELD (harp:friction, harp:phi, ...) and
 * one line naming the field. The C library's refusals carry harp_strerror's message, and their
 * identifier is derived from it (the field before the first ':', its last dotted part; with
 * "_deg" where the MATLAB field is in degrees), so refusal codes added to the library later
 * need no change here. Other identifiers: harp:unknown_field (a field neither struct has),
 * harp:nargin, harp:nargout, harp:robot, harp:load (not a 1x1 struct). Nothing is allocated
 * outside mxCreate*, so an error (which leaves the function by longjmp) leaks nothing, and no
 * input reads beyond an array: Octave keeps running (tests/test_matlab.py).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mex.h"
#include "harp_payload.h"

#define PI_180 (3.14159265358979323846 / 180.0)   /* deg -> rad as numpy's deg2rad: x * (pi/180) */

static const char *const BINDING_WORDS[] = {"force slip", "torsion slip", "lift-off", "slips unloaded",
                                            "unbounded"};
static const char *const RESULT_FIELDS[] = {"payload", "weakest_link", "binding", "per_link",
                                            "tendon_tensions"};
static const char *const ROBOT_FIELDS[] = {"links", "link_length", "tendon_radius", "channel_length",
                                           "contact_radius", "ring_radius", "friction", "link_mass", "com",
                                           "tendon_angles_deg", "max_bend_deg", "tendon_friction"};
static const char *const LOAD_FIELDS[] = {"direction", "point", "gravity", "tendon_state", "load_cap"};
#define COUNT(a) (sizeof a / sizeof a[0])

/* The array `a` as `want` doubles (0: any count), or an error harp:<id> naming `name`. */
static const double *doubles(const mxArray *a, const char *name, const char *id, size_t want)
{
    char ident[96];
    snprintf(ident, sizeof ident, "harp:%s", id);
    if (!mxIsDouble(a) || mxIsComplex(a) || mxIsSparse(a))
        mexErrMsgIdAndTxt(ident, "%s: must be real double (full), got %s%s", name,
                          mxIsComplex(a) ? "complex " : (mxIsSparse(a) ? "sparse " : ""), mxGetClassName(a));
    size_t n = mxGetNumberOfElements(a);
    if (want == 0 && n > 0 && mxGetNumberOfDimensions(a) == 2 && (mxGetM(a) == 1 || mxGetN(a) == 1))
        return mxGetPr(a);
    if (want == 0)
        mexErrMsgIdAndTxt(ident, "%s: must be a non-empty vector, got %d x %d", name,
                          (int)mxGetM(a), (int)(n / (mxGetM(a) ? mxGetM(a) : 1)));
    if (n != want)
        mexErrMsgIdAndTxt(ident, "%s: must have %d elements, got %d", name, (int)want, (int)n);
    return mxGetPr(a);
}

static double scalar(const mxArray *a, const char *name, const char *id)
{
    return doubles(a, name, id, 1)[0];
}

/* A 1x1 struct or [] (NULL: the defaults); anything else is an error harp:<what>. Unknown
 * fields are refused, naming the first one and the fields there are. */
static const mxArray *options(const mxArray *a, const char *what, const char *const *known, size_t count)
{
    if (mxIsEmpty(a) && !mxIsStruct(a) && mxIsDouble(a)) return NULL;
    char ident[32];
    snprintf(ident, sizeof ident, "harp:%s", what);
    if (!mxIsStruct(a) || mxGetNumberOfElements(a) != 1)
        mexErrMsgIdAndTxt(ident, "%s: must be a 1x1 struct or [], got %s", what,
                          mxIsStruct(a) ? "a struct array" : mxGetClassName(a));
    int fields = mxGetNumberOfFields(a);
    for (int f = 0; f < fields; f++) {
        const char *name = mxGetFieldNameByNumber(a, f);
        size_t k = 0;
        while (k < count && strcmp(name, known[k]) != 0) k++;
        if (k == count) {
            char list[400] = "";
            for (size_t j = 0; j < count; j++) {
                strncat(list, known[j], sizeof list - strlen(list) - 1);
                if (j + 1 < count) strncat(list, ", ", sizeof list - strlen(list) - 1);
            }
            mexErrMsgIdAndTxt("harp:unknown_field", "%s.%s: unknown field (%s has: %s)", what, name, what, list);
        }
    }
    return a;
}

/* The field `name` of the struct `s`, or NULL where absent (or s is NULL). */
static const mxArray *field(const mxArray *s, const char *name)
{
    return s ? mxGetField(s, 0, name) : NULL;
}

/* robot.NAME as a scalar into *dst, where the field is given. */
static void robot_scalar(const mxArray *robot, const char *name, double *dst)
{
    const mxArray *v = field(robot, name);
    char full[64];
    snprintf(full, sizeof full, "robot.%s", name);
    if (v) *dst = scalar(v, full, name);
}

/* The identifier of a C library refusal, from harp_strerror's text: the field before the first
 * ':' (its last dotted part; "_deg" added where the MATLAB field is in degrees), "error" where
 * the message names no field. */
static void refusal_id(const char *message, char *ident, size_t size)
{
    const char *colon = strchr(message, ':');
    size_t len = colon ? (size_t)(colon - message) : 0;
    for (size_t i = 0; i < len; i++) {
        char c = message[i];
        if (!(c == '_' || c == '.' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')))
            len = 0;
    }
    if (len == 0) {
        snprintf(ident, size, "harp:error");
        return;
    }
    const char *start = message;
    for (size_t i = 0; i < len; i++)
        if (message[i] == '.') start = message + i + 1;
    int n = (int)(message + len - start);
    char deg[64];
    snprintf(deg, sizeof deg, "%.*s_deg", n, start);
    for (size_t k = 0; k < COUNT(ROBOT_FIELDS); k++)
        if (strcmp(deg, ROBOT_FIELDS[k]) == 0) {
            snprintf(ident, size, "harp:%s", deg);
            return;
        }
    snprintf(ident, size, "harp:%.*s", n, start);
}

static void read_robot(const mxArray *robot, harp_robot *r, size_t n, size_t K)
{
    const mxArray *v = field(robot, "links");
    if (v) {
        double links = scalar(v, "robot.links", "links");
        if (links != (double)n)
            mexErrMsgIdAndTxt("harp:links", "robot.links: is %g, but phi has %d joints", links, (int)n);
    }
    robot_scalar(robot, "link_length", &r->link_length);
    robot_scalar(robot, "tendon_radius", &r->tendon_radius);
    robot_scalar(robot, "channel_length", &r->channel_length);
    robot_scalar(robot, "contact_radius", &r->contact_radius);
    robot_scalar(robot, "ring_radius", &r->ring_radius);
    robot_scalar(robot, "friction", &r->friction);
    robot_scalar(robot, "link_mass", &r->link_mass);
    robot_scalar(robot, "tendon_friction", &r->tendon_friction);
    r->com[0] = -r->link_length / 2;                 /* as Robot: [-L/2, 0, 0] of this L */
    if ((v = field(robot, "com"))) {
        const double *c = doubles(v, "robot.com", "com", 3);
        for (int a = 0; a < 3; a++) r->com[a] = c[a];
    }
    if ((v = field(robot, "tendon_angles_deg"))) {
        const double *a = doubles(v, "robot.tendon_angles_deg", "tendon_angles_deg", 0);
        size_t m = mxGetNumberOfElements(v);
        if (m != K)
            mexErrMsgIdAndTxt("harp:tensions", "tensions: expected %d (one per tendon in "
                              "robot.tendon_angles_deg), got %d", (int)m, (int)K);
        for (size_t k = 0; k < K && k < HARP_MAX_TENDONS; k++) r->tendon_angles[k] = a[k] * PI_180;
    }
    if ((v = field(robot, "max_bend_deg")) && !(mxIsEmpty(v) && mxIsDouble(v))) {
        double deg = scalar(v, "robot.max_bend_deg", "max_bend_deg");   /* Inf or []: no limit */
        r->max_bend = isinf(deg) && deg > 0 ? INFINITY : deg * PI_180;
    }
}

static void read_load(const mxArray *load, harp_load *l)
{
    static const char *const vectors[] = {"direction", "point", "gravity"};
    double *dst[] = {l->direction, l->point, l->gravity};
    for (int i = 0; i < 3; i++) {
        const mxArray *v = field(load, vectors[i]);
        char full[32];
        snprintf(full, sizeof full, "load.%s", vectors[i]);
        if (v) memcpy(dst[i], doubles(v, full, vectors[i], 3), 3 * sizeof(double));
    }
    const mxArray *v = field(load, "tendon_state");
    if (v) {
        static const char *const states[] = {"pulled", "released", "worst"};
        static const int codes[] = {HARP_PULLED, HARP_RELEASED, HARP_WORST};
        char text[16] = "";
        int k = 3;
        if (mxIsChar(v) && mxGetM(v) <= 1 && mxGetN(v) < sizeof text && mxGetString(v, text, sizeof text) == 0)
            for (k = 0; k < 3 && strcmp(text, states[k]) != 0; k++) {}
        if (k == 3)
            mexErrMsgIdAndTxt("harp:tendon_state", "load.tendon_state: must be 'pulled', 'released' or 'worst'");
        l->tendon_state = codes[k];
    }
    if ((v = field(load, "load_cap"))) l->load_cap = scalar(v, "load.load_cap", "load_cap");
}

void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[])
{
    if (nrhs < 3 || nrhs > 5)
        mexErrMsgIdAndTxt("harp:nargin", "harp.payload: expected (phi, theta, tensions[, robot[, load]]), "
                          "got %d arguments", nrhs);
    if (nlhs > 1)
        mexErrMsgIdAndTxt("harp:nargout", "harp.payload: one output (a struct), %d asked for", nlhs);
    const double *phi = doubles(prhs[0], "phi", "phi", 0);
    size_t n = mxGetNumberOfElements(prhs[0]);
    const double *theta = doubles(prhs[1], "theta", "theta", 0);
    if (mxGetNumberOfElements(prhs[1]) != n)
        mexErrMsgIdAndTxt("harp:theta", "theta: has %d elements, phi has %d (one per joint)",
                          (int)mxGetNumberOfElements(prhs[1]), (int)n);
    const double *tensions = doubles(prhs[2], "tensions", "tensions", 0);
    size_t K = mxGetNumberOfElements(prhs[2]);
    const mxArray *robot = nrhs > 3 ? options(prhs[3], "robot", ROBOT_FIELDS, COUNT(ROBOT_FIELDS)) : NULL;
    const mxArray *load = nrhs > 4 ? options(prhs[4], "load", LOAD_FIELDS, COUNT(LOAD_FIELDS)) : NULL;

    /* sizes beyond int are refused by the library's range checks, never truncated into them */
    harp_robot r;
    harp_robot_default(&r, n > HARP_MAX_LINKS ? HARP_MAX_LINKS + 1 : (int)n,
                       K > HARP_MAX_TENDONS ? HARP_MAX_TENDONS + 1 : (int)K);
    read_robot(robot, &r, n, K);
    harp_load l;
    harp_load_default(&l);
    read_load(load, &l);

    /* the robot and load checks first (links <= HARP_MAX_LINKS, tendons <= HARP_MAX_TENDONS):
     * nothing is allocated for sizes the library refuses. The segment tensions come row-major
     * (n x K) into `rows`: a stack buffer for the usual sizes, mxMalloc beyond (freed by MATLAB
     * and Octave on an error too). */
    mxArray *per_link = NULL, *segments = NULL;
    double stack[4096], *rows = stack;
    harp_result out;
    memset(&out, 0, sizeof out);
    int rc = harp_check(&r, &l);
    if (rc == 0) {
        per_link = mxCreateDoubleMatrix(1, n, mxREAL);
        segments = mxCreateDoubleMatrix(n, K, mxREAL);
        if (n * K > 4096) rows = mxMalloc(n * K * sizeof(double));
        out.per_link = mxGetPr(per_link);
        out.tendon_tensions = rows;
        rc = harp_payload(&r, &l, phi, theta, tensions, &out);
    }
    if (rc < 0) {
        const char *message = harp_strerror(rc);
        char ident[96];
        refusal_id(message, ident, sizeof ident);
        if (rows != stack) mxFree(rows);
        if (per_link) mxDestroyArray(per_link);
        if (segments) mxDestroyArray(segments);
        mexErrMsgIdAndTxt(ident, "%s", message);
    }
    double *dst = mxGetPr(segments);            /* C's [i K + k] to column-major (i, k) = [i + k n] */
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; k < K; k++) dst[i + k * n] = rows[i * K + k];
    if (rows != stack) mxFree(rows);

    mxArray *result = mxCreateStructMatrix(1, 1, (int)COUNT(RESULT_FIELDS), (const char **)RESULT_FIELDS);
    mxSetField(result, 0, "payload", mxCreateDoubleScalar(out.payload));
    mxSetField(result, 0, "weakest_link", mxCreateDoubleScalar((double)out.weakest_link));
    char other[32];                              /* a code this gateway does not know: its number */
    snprintf(other, sizeof other, "binding %d", out.binding);
    mxSetField(result, 0, "binding", mxCreateString(out.binding >= 0 && out.binding < (int)COUNT(BINDING_WORDS)
                                                    ? BINDING_WORDS[out.binding] : other));
    mxSetField(result, 0, "per_link", per_link);
    mxSetField(result, 0, "tendon_tensions", segments);
    plhs[0] = result;
}

/* Test driver of the C library (tests/test_clib.py builds it with -std=c99 -Wall -Wextra -Werror,
 * and again with -fsanitize=address,undefined).
 *
 * stdin: a count of cases, then per case (whitespace-separated, C99 strtod numbers: nan, inf)
 *   links tendons tendon_state load_cap max_bend
 *   link_length tendon_radius channel_length contact_radius ring_radius friction link_mass
 *   tendon_friction com0 com1 com2
 *   m a_1..a_m                      (tendon angles, rad; m <= HARP_MAX_TENDONS)
 *   direction[3] point[3] gravity[3]
 *   m phi_1..phi_m   m theta_1..theta_m   m T_1..T_m
 *   want_tensions (0 or 1)
 *   load_link nloads, then per load: link point[3] force[3] moment[3]   (harp_payload_loads)
 * Each array is allocated with exactly its m entries, so a read beyond them is the sanitizer's.
 * stdout per case: rc payload weakest_link binding per_link[links] [tensions[links x tendons]],
 * %.17g; where rc < 0, rc and whether out or its arrays were written (1) or left as they were (0). Before the cases: the API's own hostile calls (NULL
 * arguments, every code's message), then "selftest ok".
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harp_payload.h"

static double next(void)
{
    char tok[64];
    if (scanf("%63s", tok) != 1) {
        fprintf(stderr, "clib_cases: truncated input\n");
        exit(3);
    }
    return strtod(tok, NULL);
}

static double *array(int *m)
{
    *m = (int)next();
    double *a = malloc(sizeof(double) * (size_t)(*m > 0 ? *m : 1));
    if (!a) exit(4);
    for (int k = 0; k < *m; k++) a[k] = next();
    return a;
}

static int selftest(void)
{
    harp_robot r;
    harp_load l;
    harp_robot_default(&r, 4, 3);
    harp_load_default(&l);
    double phi[4] = {0.01, 0.02, 0.03, 0.04}, theta[4] = {0, 0, 0, 0}, T[3] = {20, 20, 20};
    harp_result out;
    memset(&out, 0, sizeof out);
    if (harp_payload(NULL, &l, phi, theta, T, &out) != HARP_ENULL) return 1;
    if (harp_payload(&r, NULL, phi, theta, T, &out) != HARP_ENULL) return 2;
    if (harp_payload(&r, &l, NULL, theta, T, &out) != HARP_ENULL) return 3;
    if (harp_payload(&r, &l, phi, NULL, T, &out) != HARP_ENULL) return 4;
    if (harp_payload(&r, &l, phi, theta, NULL, &out) != HARP_ENULL) return 5;
    if (harp_payload(&r, &l, phi, theta, T, NULL) != HARP_ENULL) return 6;
    if (harp_check(NULL, &l) != HARP_ENULL) return 7;
    harp_robot_default(NULL, 4, 3);                /* ignored, no crash */
    harp_load_default(NULL);
    for (int c = -40; c <= 5; c++)
        if (harp_strerror(c) == NULL || harp_strerror(c)[0] == 0) return 8;
    /* every int has a message: INT_MIN too (no -code overflow, which UBSan would stop here) */
    if (strcmp(harp_strerror(INT_MIN), harp_strerror(-1000)) != 0 || harp_strerror(INT_MAX)[0] == 0) return 12;
    if (strstr(harp_strerror(HARP_ECHANNEL_TOO_LONG), "channel_length") == NULL) return 9;
    /* out is left as it was on a refusal */
    out.payload = 42.0;
    r.friction = NAN;
    if (harp_payload(&r, &l, phi, theta, T, &out) != HARP_EFRICTION || out.payload != 42.0) return 10;
    /* per_link NULL is allowed */
    harp_robot_default(&r, 4, 3);
    out.per_link = NULL;
    out.tendon_tensions = NULL;
    if (harp_payload(&r, &l, phi, theta, T, &out) != 0 || !(out.payload > 0)) return 11;
    /* harp_payload_loads: its own refusals, and no loads is harp_payload */
    harp_point_load pl = {2, {0, 0, 0}, {0, 0, -0.1}, {0, 0, 0}};
    double plain = out.payload;
    if (harp_payload_loads(&r, &l, 0, NULL, 0, phi, theta, T, &out) != 0 || out.payload != plain) return 12;
    if (harp_payload_loads(&r, &l, 5, &pl, 1, phi, theta, T, &out) != HARP_ELOAD_LINK) return 13;
    if (harp_payload_loads(&r, &l, -1, &pl, 1, phi, theta, T, &out) != HARP_ELOAD_LINK) return 14;
    if (harp_payload_loads(&r, &l, 0, NULL, 1, phi, theta, T, &out) != HARP_ENLOADS) return 15;
    if (harp_payload_loads(&r, &l, 0, &pl, HARP_MAX_LOADS + 1, phi, theta, T, &out) != HARP_ENLOADS) return 16;
    if (harp_payload_loads(&r, &l, 0, &pl, -1, phi, theta, T, &out) != HARP_ENLOADS) return 17;
    pl.link = 5;
    if (harp_payload_loads(&r, &l, 0, &pl, 1, phi, theta, T, &out) != HARP_ELOADS_LINK) return 18;
    pl.link = 0;
    if (harp_payload_loads(&r, &l, 0, &pl, 1, phi, theta, T, &out) != HARP_ELOADS_LINK) return 19;
    pl.link = 2;
    pl.force[1] = NAN;
    if (harp_payload_loads(&r, &l, 0, &pl, 1, phi, theta, T, &out) != HARP_ELOADS_VALUE) return 20;
    pl.force[1] = 0;
    pl.moment[0] = 2e12;
    if (harp_payload_loads(&r, &l, 0, &pl, 1, phi, theta, T, &out) != HARP_ELOADS_VALUE) return 21;
    if (strstr(harp_strerror(HARP_ELOADS_VALUE), "loads") == NULL) return 22;
    return 0;
}

int main(void)
{
    int bad = selftest();
    if (bad) {
        printf("selftest failed %d\n", bad);
        return 1;
    }
    printf("selftest ok\n");
    int cases = (int)next();
    for (int c = 0; c < cases; c++) {
        harp_robot r;
        harp_load l;
        memset(&r, 0, sizeof r);
        memset(&l, 0, sizeof l);
        r.links = (int)next();
        r.tendons = (int)next();
        l.tendon_state = (int)next();
        l.load_cap = next();
        r.max_bend = next();
        r.link_length = next();
        r.tendon_radius = next();
        r.channel_length = next();
        r.contact_radius = next();
        r.ring_radius = next();
        r.friction = next();
        r.link_mass = next();
        r.tendon_friction = next();
        for (int a = 0; a < 3; a++) r.com[a] = next();
        int m;
        double *angles = array(&m);
        for (int k = 0; k < m && k < HARP_MAX_TENDONS; k++) r.tendon_angles[k] = angles[k];
        free(angles);
        for (int a = 0; a < 3; a++) l.direction[a] = next();
        for (int a = 0; a < 3; a++) l.point[a] = next();
        for (int a = 0; a < 3; a++) l.gravity[a] = next();
        int np_, nt, nT;
        double *phi = array(&np_), *theta = array(&nt), *T = array(&nT);
        int want = (int)next();
        int load_link = (int)next(), nl = (int)next();
        harp_point_load *loads = malloc(sizeof(harp_point_load) * (size_t)(nl > 0 ? nl : 1));
        if (!loads) exit(4);
        for (int q = 0; q < nl; q++) {
            loads[q].link = (int)next();
            for (int a = 0; a < 3; a++) loads[q].point[a] = next();
            for (int a = 0; a < 3; a++) loads[q].force[a] = next();
            for (int a = 0; a < 3; a++) loads[q].moment[a] = next();
        }
        int n = r.links > 0 && r.links <= HARP_MAX_LINKS ? r.links : 1, K = r.tendons > 0 ? r.tendons : 1;
        if (K > HARP_MAX_TENDONS) K = 1;
        double *per = malloc(sizeof(double) * (size_t)n), *tt = want ? malloc(sizeof(double) * (size_t)n * K) : NULL;
        const double mark = -7.25;                  /* out as the caller left it */
        for (int i = 0; i < n; i++) per[i] = mark;
        for (int i = 0; want && i < n * K; i++) tt[i] = mark;
        harp_result out;
        memset(&out, 0, sizeof out);
        out.payload = mark;
        out.weakest_link = out.binding = -7;
        out.per_link = per;
        out.tendon_tensions = tt;
        int rc = (load_link == 0 && nl == 0) ? harp_payload(&r, &l, phi, theta, T, &out)
                 : harp_payload_loads(&r, &l, load_link, nl > 0 ? loads : NULL, nl, phi, theta, T, &out);
        if (rc < 0) {
            int touched = out.payload != mark || out.weakest_link != -7 || out.binding != -7 || out.per_link != per ||
                          out.tendon_tensions != tt;
            for (int i = 0; i < n; i++) touched |= per[i] != mark;
            for (int i = 0; want && i < n * K; i++) touched |= tt[i] != mark;
            printf("%d %d\n", rc, touched);
        } else {
            printf("%d %.17g %d %d", rc, out.payload, out.weakest_link, out.binding);
            for (int i = 0; i < r.links; i++) printf(" %.17g", per[i]);
            if (want)
                for (int i = 0; i < r.links * r.tendons; i++) printf(" %.17g", tt[i]);
            printf("\n");
        }
        free(phi);
        free(theta);
        free(T);
        free(per);
        free(tt);
        free(loads);
    }
    return 0;
}

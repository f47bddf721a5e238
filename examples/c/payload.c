/* The payload of the paper's prototype from C, with the harp_nlp C library (C99, libm only).
 *
 *   INC=$(python -c "import harp_nlp; print(harp_nlp.c_include())")
 *   cc -std=c99 -O3 -fno-math-errno -fno-trapping-math -I"$INC" examples/c/payload.c "$INC/harp_payload.c" \
 *      -lm -o payload
 *   ./payload [BEND_DEG [TWIST_DEG [TENSION_N]]]
 *
 * A 20-link snake with three tendons, every joint bent by BEND_DEG (default 0: straight) in the
 * plane TWIST_DEG (default 0), each tendon pulled with TENSION_N (default 35 N), a weight hung
 * from its tip: problems/straight.yaml when run with no arguments (harp-nlp solve gives the same
 * number). Prints the payload, the joint that slips first and how.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "harp_payload.h"

int main(int argc, char **argv)
{
    const double deg = 3.14159265358979323846 / 180.0;
    double bend = argc > 1 ? atof(argv[1]) : 0.0, twist = argc > 2 ? atof(argv[2]) : 0.0;
    double tension = argc > 3 ? atof(argv[3]) : 35.0;
    enum { LINKS = 20, TENDONS = 3 };

    harp_robot robot;
    harp_robot_default(&robot, LINKS, TENDONS);          /* the paper's prototype (docs/model.md §7) */
    harp_load load;
    harp_load_default(&load);                            /* a weight at the tip: direction (0, 0, -1) */

    double phi[LINKS], theta[LINKS], tensions[TENDONS], per_link[LINKS];
    for (int i = 0; i < LINKS; i++) {
        phi[i] = bend * deg;                             /* rad */
        theta[i] = twist * deg;
    }
    for (int k = 0; k < TENDONS; k++) tensions[k] = tension;   /* N */

    harp_result out;
    out.per_link = per_link;                             /* every joint's payload, or NULL */
    out.tendon_tensions = NULL;
    int rc = harp_payload(&robot, &load, phi, theta, tensions, &out);
    if (rc < 0) {                                        /* bad input: the field is named */
        fprintf(stderr, "payload: %s\n", harp_strerror(rc));
        return 2;
    }
    static const char *const how[] = {"force slip", "torsion slip", "lift-off"};
    if (out.binding == HARP_UNBOUNDED)
        printf("unbounded: no joint slips under any load along the direction\n");
    else if (out.payload == 0)                           /* binding: what fails at F = 0 */
        printf("payload 0 N: joint %d slips under the snake's own weight, without a load (%s)\n", out.weakest_link,
               how[out.binding]);
    else
        printf("payload %.4f N, joint %d slips first (%s)\n", out.payload, out.weakest_link, how[out.binding]);
    return 0;
}

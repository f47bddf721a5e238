/* The C library's own elementary functions (static in harp_payload.c, hence #included) on the
 * lines read from stdin, one result "%.17g" a line (tests/test_clib.py compares them with numpy's
 * in ulps):
 *   "a y x"   atan2_pos(y, x), the turn angles' atan2 (tendon_block)
 *   "s x"     sin x and cos x from sincos_block, the joint angles' (frames), consecutive
 *             lines in one call (the vector loop, as the kinematics calls it)
 *   "c x"     cbrt_harp(x), the resolvent cubic's cube root (quartic_block)
 *   "o n L phi_1..phi_n theta_1..theta_n"
 *             harp_link_origins of n links of length L: 3 (n + 1) numbers, or the error code                  */
#include <stdio.h>

#include "harp_payload.c"

#define BATCH 4096

static double xs[BATCH], ss[BATCH], cs[BATCH];
static int nx = 0;

static void flush(void)                 /* the "s" lines so far, through the block loop at once */
{
    sincos_block(nx, xs, ss, cs);
    for (int q = 0; q < nx; q++) printf("%.17g %.17g\n", ss[q], cs[q]);
    nx = 0;
}

int main(void)
{
    char kind[2];
    double y, x;
    int n;
    while (scanf("%1s", kind) == 1) {
        if (kind[0] == 's' && scanf("%lf", &x) == 1) {
            xs[nx++] = x;
            if (nx == BATCH) flush();
            continue;
        }
        flush();
        if (kind[0] == 'a' && scanf("%lf %lf", &y, &x) == 2) {
            printf("%.17g\n", atan2_pos(y, x));
        } else if (kind[0] == 'c' && scanf("%lf", &x) == 1) {
            printf("%.17g\n", cbrt_harp(x));
        } else if (kind[0] == 'o' && scanf("%d %lf", &n, &y) == 2 && n >= 1 && n <= HARP_MAX_LINKS) {
            static double phi[HARP_MAX_LINKS], theta[HARP_MAX_LINKS], origins[3 * (HARP_MAX_LINKS + 1)];
            for (int i = 0; i < 2 * n; i++)
                if (scanf("%lf", i < n ? &phi[i] : &theta[i - n]) != 1) return 1;
            harp_robot robot;
            harp_robot_default(&robot, n, 3);
            robot.link_length = y;
            int rc = harp_link_origins(&robot, phi, theta, origins);
            if (rc) printf("%d\n", rc);
            else
                for (int i = 0; i < 3 * (n + 1); i++) printf("%.17g\n", origins[i]);
        } else {
            return 1;
        }
    }
    flush();
    return 0;
}

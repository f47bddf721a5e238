/* The C library's own elementary functions (static in harp_payload.c, hence #included) on the
 * lines read from stdin, one result "%.17g" a line (tests/test_clib.py compares them with numpy's
 * in ulps):
 *   "a y x"   atan2_pos(y, x), the turn angles' atan2 (tendon_block)
 *   "s x"     sin x and cos x from sincos_block, the joint angles' (frames)
 *   "c x"     cbrt_harp(x), the resolvent cubic's cube root (quartic_block)                  */
#include <stdio.h>

#include "harp_payload.c"

int main(void)
{
    char kind[2];
    double y, x, s, c;
    while (scanf("%1s", kind) == 1) {
        if (kind[0] == 'a' && scanf("%lf %lf", &y, &x) == 2) {
            printf("%.17g\n", atan2_pos(y, x));
        } else if (kind[0] == 's' && scanf("%lf", &x) == 1) {
            sincos_block(1, &x, &s, &c);
            printf("%.17g %.17g\n", s, c);
        } else if (kind[0] == 'c' && scanf("%lf", &x) == 1) {
            printf("%.17g\n", cbrt_harp(x));
        } else {
            return 1;
        }
    }
    return 0;
}

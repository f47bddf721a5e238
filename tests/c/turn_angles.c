/* The C library's turn-angle atan2 (atan2_pos, static in harp_payload.c, hence #included) on the
 * pairs "y x" read from stdin, one "%.17g" a line (tests/test_clib.py compares it with numpy's
 * arctan2 in ulps). */
#include <stdio.h>

#include "harp_payload.c"

int main(void)
{
    double y, x;
    while (scanf("%lf %lf", &y, &x) == 2) printf("%.17g\n", atan2_pos(y, x));
    return 0;
}

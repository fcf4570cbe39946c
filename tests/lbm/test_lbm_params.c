/* Setup checks: bad parameters are refused with a message naming the value
 * and the limit; nothing aborts. */
#include "lbm.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>

static cp_status make(cp_lbm_params p, cp_msg *m)
{
    cp_lbm *l = NULL;
    cp_status s = cp_lbm_create(&l, &p, m);
    cp_lbm_destroy(&l);
    return s;
}

int main(void)
{
    cp_lbm_params p;
    cp_msg m = {""};
    cp_lbm_params_default(&p);
    p.nx = p.ny = p.nz = 4;
    cp_check_ok(make(p, &m), &m, "a 4x4x4 periodic box");

    cp_lbm_params q = p;
    q.tau = 0.5;
    cp_check_error(make(q, &m), CP_ERR_PARAM, &m, "below the stability margin", "tau = 1/2");
    q.tau = 0.5003;
    cp_check_error(make(q, &m), CP_ERR_PARAM, &m, "tau = 0.5003", "tau = 0.5003 names the value");
    q.tau = NAN;
    cp_check_error(make(q, &m), CP_ERR_PARAM, &m, "tau", "tau = NaN");
    q = p;
    q.ny = 0;
    cp_check_error(make(q, &m), CP_ERR_PARAM, &m, "ny = 0", "zero cells in y");
    q = p;
    q.nx = q.ny = q.nz = 100000;
    cp_check_error(make(q, &m), CP_ERR_NOMEM, &m, "too large", "1e15 cells refused before allocating");
    q = p;
    q.periodic[2] = 7;
    cp_check_error(make(q, &m), CP_ERR_PARAM, &m, "periodic[z]", "bad periodic flag");
    q = p;
    q.collision = CP_COLLIDE_TRT;
    q.magic = -1; /* <= 0 selects the default 3/16 */
    cp_check_ok(make(q, &m), &m, "TRT with default magic parameter");
    q.magic = 1e9;
    cp_check_error(make(q, &m), CP_ERR_PARAM, &m, "magic", "TRT magic parameter out of range");
    q = p;
    q.body_force[1] = INFINITY;
    cp_check_error(make(q, &m), CP_ERR_PARAM, &m, "not finite", "infinite body force");

    cp_check_ok(cp_lbm_check_velocity(0.05, &m), &m, "|u| = 0.05 passes the Mach check");
    cp_check_error(cp_lbm_check_velocity(0.2, &m), CP_ERR_UNSTABLE, &m, "exceeds the limit", "|u| = 0.2 refused");
    cp_check_error(cp_lbm_check_velocity(NAN, &m), CP_ERR_UNSTABLE, &m, "not finite", "NaN velocity");

    cp_lbm_params big = p;
    big.nx = 256; big.ny = 128; big.nz = 128;
    double need = (double)cp_lbm_bytes(&big);
    cp_check(need > 19.0 * 256 * 128 * 128 * sizeof(cp_real), "cp_lbm_bytes covers the populations (%.0f bytes)", need);
    return cp_test_finish();
}

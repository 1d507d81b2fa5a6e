/* ctrl_step_ns: one control cycle of the firmware core (HSMC step + allocation + voltage map),
 * native. Median over batches; the inputs move along the default helix so no branch is
 * constant-folded. Also reports the STA and PID variants and traj_eval. */
#include "bench_util.h"

#include <stdio.h>

#include "control/alloc.h"
#include "control/ctrl.h"
#include "control/thrmap.h"
#include "control/traj.h"

#define BATCH 2000
#define NBATCH 101

/* Keeps results alive so the optimiser cannot drop the work. */
static volatile float g_sink;

static double bench_cycle(ctrl_kind kind, int with_traj)
{
    traj_config tc;
    traj_config_default(&tc);
    traj_t tr;
    ctrl_config cc;
    ctrl_config_default(&cc);
    ctrl_t c;
    alloc_config ac;
    alloc_config_default(&ac);
    alloc_t a;
    thrmap_config mc;
    thrmap_config_default(&mc);
    thrmap_t m;
    if (traj_init(&tr, &tc) != TRAJ_OK || ctrl_init(&c, &cc, kind) != CTRL_OK ||
        alloc_init(&a, &ac) != ALLOC_OK || thrmap_init(&m, &mc) != THRMAP_OK) {
        fprintf(stderr, "bench_control: init failed\n");
        exit(1);
    }
    const float eta0[6] = {0, 0, 0, 0, 0, 0};
    traj_start(&tr, 0.0f, eta0);
    ctrl_start(&c, 0.0f);
    /* Precomputed references so only the measured functions are timed. */
    static traj_ref refs[BATCH];
    for (int k = 0; k < BATCH; ++k) {
        traj_eval(&tr, 10.0f + 0.01f * (float)k, &refs[k]);
    }
    double times[NBATCH];
    float t = 10.0f;
    for (int b = 0; b < NBATCH; ++b) {
        const double t_start = bench_now_s();
        for (int k = 0; k < BATCH; ++k) {
            traj_ref rr;
            const traj_ref *r = &refs[k];
            if (with_traj) {
                traj_eval(&tr, t, &rr);
                r = &rr;
            }
            float eta[6], nu[6];
            for (int i = 0; i < 6; ++i) {
                eta[i] = r->eta[i] + 0.01f;
                nu[i] = 0.1f * r->eta_dot[i];
            }
            ctrl_output out;
            (void)ctrl_step(&c, r, eta, nu, t, 0.01f, &out);
            alloc_result ar;
            alloc_solve(&a, out.tau, &ar);
            ctrl_set_saturation(&c, ar.sat_mask);
            float volts[4];
            thrmap_volts(&m, ar.thrust_n, volts);
            g_sink = volts[0] + volts[3];
            t += 0.01f;
        }
        times[b] = (bench_now_s() - t_start) / (double)BATCH;
    }
    return bench_median(times, NBATCH) * 1e9;
}

int main(void)
{
    printf("ctrl_step_ns %.1f\n", bench_cycle(CTRL_HSMC, 0));
    printf("ctrl_step_sta_ns %.1f\n", bench_cycle(CTRL_STA, 0));
    printf("ctrl_step_pid_ns %.1f\n", bench_cycle(CTRL_PID, 0));
    printf("ctrl_step_with_traj_ns %.1f\n", bench_cycle(CTRL_HSMC, 1));
    return 0;
}

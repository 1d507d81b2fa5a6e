/* sil_rt_factor: simulated seconds per wall second for paper_helix with HSMC, the full stack
 * in the loop (plant 1 kHz RK4 + sensors + INS/KF + controller + allocation + voltage map),
 * one core, without writing log.csv (metrics are still computed). Best of 3 runs, since a
 * shared machine only ever makes a run slower. */
#include <stdio.h>

#include "sil.h"

int main(void)
{
    sil_options o = {0};
    o.scenario = "paper_helix";
    o.controller = "hsmc";
    o.seed = 1;
    o.no_log = true;
    double best = 0.0;
    for (int i = 0; i < 3; ++i) {
        sil_result r;
        if (sil_run(&o, &r) < 0) {
            fprintf(stderr, "bench_sil: %s\n", r.error);
            return 1;
        }
        if (r.rt_factor > best) {
            best = r.rt_factor;
        }
    }
    printf("sil_rt_factor %.1f\n", best);
    return 0;
}

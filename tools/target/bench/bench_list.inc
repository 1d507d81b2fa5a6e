/*
 * The instruction-count benchmarks of the emulated target, one line each:
 *   BENCH(name, call)                  call is timed; inputs are the harness's g_* arrays
 *   BENCH_SETUP(name, setup, call)     setup runs once (untimed) before the repetitions
 * The key printed is m4_<name>_instr. The module a line needs must be linked in
 * tools/target/bench/CMakeLists.txt (ROV_BENCH_LIBS) and its header included in bench_m4.c.
 * To come when they land: m4_ins_predict_instr, m4_hsmc_instr, m4_cycle_instr.
 */
BENCH(kin6_j_mul, (void)kin6_j_mul(g_eta, g_nu, g_out6))
BENCH(kin6_jt_mul, (void)kin6_jt_mul(g_eta, g_nu, g_out6))
BENCH(matn_mul_15, matn_mul(g_c15, g_a15, g_b15, 15u, 15u, 15u))
BENCH(matn_apat_15, matn_apat(g_c15, g_a15, g_p15, g_w15, 15u))
BENCH_SETUP(matn_cholesky_15, matn_symmetrise(g_p15, 15u), (void)matn_cholesky(g_c15, g_p15, 15u))

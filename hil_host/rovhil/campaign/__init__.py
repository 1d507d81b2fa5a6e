"""Campaigns: Monte Carlo robustness studies and fair gain tuning over rov_sil, run on Dask."""

"""huhr_eval: replay against recorded bags, golden bags, KPIs, reports, figures, snapshots, sweeps and seed campaigns."""

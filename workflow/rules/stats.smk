# stats stage: every evaluation output -> the tidy tables of results/stats/ (picker/stats/__init__.py
# documents their columns). The command reads exactly the files given as inputs.

from picker.stats.run import TABLES as STATS_TABLES  # the tables the stats command writes
# external_results (config): runs in foreign layouts; with `only: true` nothing of the pipeline is read.
STATS_EXTERNAL = config.get("external_results") or {}
STATS_EXTERNAL_ONLY = bool(STATS_EXTERNAL.get("only"))
STATS_EXTERNAL_FILES = [entry["path"] for entry in STATS_EXTERNAL.get("runs") or []]
# Time limit: bootstrap cost grows with configurations x seeds x resamples; measured on one core,
# one scenario of 15 configurations x 2 seeds x 2000 resamples took ~95 s (rliable, mostly
# probability of improvement); 4x margin.
STATS_REPS = int((config.get("stats") or {}).get("bootstrap_reps", 2000))
STATS_CONFIGS = max(1, len(SCENARIOS)) * (len(VARIANTS) * len(TERMS) * 2 + len(MEMBERS) + 1)
STATS_RUNTIME = max(10, int(4 * STATS_CONFIGS * STATS_REPS * len(PICKER_SEEDS) / 2 * 95 / (15 * 2000) / 60) + 1)


rule stats:
    input:
        unpack(stats_inputs) if not STATS_EXTERNAL_ONLY else [],
        config_json=CONFIG_JSON,
        external_results=STATS_EXTERNAL_FILES,
    output:
        json=f"{STATS_DIR}/stats.json",
        tables=expand(f"{STATS_DIR}/{{table}}.csv", table=STATS_TABLES),
    log:
        "logs/stats.log",
    benchmark:
        "benchmarks/stats.tsv"
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=STATS_RUNTIME,
        mem_mb=4000,
        cpus_per_task=1,
    shell:
        "python -m picker stats --config {input.config_json} --results results"
        " --out $(dirname {output.json}) {input} > {log} 2>&1"

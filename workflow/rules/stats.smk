# stats stage: every evaluation output -> the tidy tables of results/stats/ (picker/stats/__init__.py
# documents their columns). The command reads exactly the files given as inputs.

STATS_TABLES = [
    "episodes", "evaluations", "runs", "curves", "selection_summary", "selections", "figure6",
    "aggregates", "improvement", "profiles", "efficiency", "tests", "claims", "paper",
]
# external_results (config): runs in foreign layouts; with `only: true` nothing of the pipeline is read.
STATS_EXTERNAL = config.get("external_results") or {}
STATS_EXTERNAL_ONLY = bool(STATS_EXTERNAL.get("only"))
STATS_EXTERNAL_FILES = [entry["path"] for entry in STATS_EXTERNAL.get("runs") or []]


rule compute_stats:
    input:
        unpack(stats_inputs) if not STATS_EXTERNAL_ONLY else [],
        config_json=CONFIG_JSON,
        external_results=STATS_EXTERNAL_FILES,
    output:
        json=f"{STATS_DIR}/stats.json",
        tables=expand(f"{STATS_DIR}/{{table}}.csv", table=STATS_TABLES),
    log:
        "logs/compute_stats.log",
    benchmark:
        "benchmarks/compute_stats.tsv"
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=4000,
        cpus_per_task=1,
    shell:
        "python -m picker stats --config {input.config_json} --results results"
        " --out $(dirname {output.json}) {input} > {log} 2>&1"

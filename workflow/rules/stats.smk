# stats stage: every evaluation output -> the tidy tables of results/stats/ (picker/stats/__init__.py
# documents their columns). The command reads exactly the files given as inputs.


rule stats:
    input:
        unpack(STAGES.stats_inputs),
        config_json=CONFIG_JSON,
        external_results=STAGES.stats_external_files(),
        later_waves=stats_later_waves,
    output:
        json=STATS_JSON,
        tables=[layout.table_path(name) for name in STATS_TABLES],
    log:
        "logs/stats.log",
    benchmark:
        "benchmarks/stats.tsv"
    conda:
        "../envs/picker.yaml"
    threads: STATS_THREADS  # the rliable bootstrap's (env, scenario, table) parts in parallel; the tables do not change
    resources:
        runtime=STAGES.stats_runtime(),
        mem_mb=4000,
        cpus_per_task=STATS_THREADS,
    shell:
        "python -m picker stats --config {input.config_json} --results results"
        " --out $(dirname {output.json}) --threads {threads} {input} > {log} 2>&1"

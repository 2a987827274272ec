# The resolved config (after --config overrides), its sha256 and package versions: provenance
# for every later stage, and the stats/report stages' view of what was configured.


rule config:
    output:
        CONFIG_JSON,
    params:
        config=json.dumps(CONFIG.raw, sort_keys=True),
    log:
        "logs/config.log",
    benchmark:
        "benchmarks/config.tsv"
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
        cpus_per_task=1,
    shell:
        "python -m picker config --json {params.config:q} --out {output} > {log} 2>&1"

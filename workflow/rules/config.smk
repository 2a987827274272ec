# The resolved config (after --config overrides), its sha256 and package versions: provenance
# for every later stage, and the stats/report stages' view of what was configured.


rule resolved_config:
    output:
        CONFIG_JSON,
    params:
        config=json.dumps(config, sort_keys=True),
    log:
        "logs/resolved_config.log",
    benchmark:
        "benchmarks/resolved_config.tsv"
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
        cpus_per_task=1,
    shell:
        "python -m picker check-config --json {params.config:q} --out {output} > {log} 2>&1"

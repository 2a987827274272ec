# audit stage (sequential claims audit only, config audit.sequential: true): after each wave of picker seeds,
# recompute the claims and plan the next wave (picker/stats/audit.py). A checkpoint: the next wave's jobs are
# known only once it has run. The stats stage reads every wave's results (common.smk: audit_later_files).


checkpoint audit:
    input:
        unpack(audit_inputs),
    output:
        AUDIT_WAVE_JSON,
    wildcard_constraints:
        wave=r"\d+",
    log:
        "logs/audit/wave{wave}.log",
    benchmark:
        "benchmarks/audit/wave{wave}.tsv"
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=STAGES.stats_runtime(),
        mem_mb=4000,
        cpus_per_task=1,
    shell:
        "python -m picker audit --config {input.config_json} --wave {wildcards.wave} --out {output}"
        " {input.files} > {log} 2>&1"

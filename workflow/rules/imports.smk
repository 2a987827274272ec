# External sub-policy stage: one job per (env, external entry). Verifies the files the config
# names (sha256 before anything is unpickled), converts them to an SB3 2.x policy.zip (+
# normalization.npz) and re-evaluates it; see picker/imports/convert.py and docs/results-layout.md.
# Entries named by `url:` or `hub:` are first fetched by imports_fetch, the only job that reaches
# the network (picker/imports/fetch.py): building and dry-running the DAG needs none.

# Download (or find in the cache) and verify one url/hub entry; writes the receipt the import reads.
# A local rule: on a cluster it runs where Snakemake runs, which usually has network access.
rule imports_fetch:
    output:
        EXTERNAL_SOURCE_JSON,
    params:
        entry=STAGES.import_entry_json,
        index=STAGES.import_index,
        cache=STAGES.import_cache_dir,
        policy=STAGES.import_sha256_policy,
    log:
        log_path("imports_fetch", "{name}"),
    benchmark:
        bench_path("imports_fetch", "{name}")
    conda:
        "../envs/picker.yaml"
    localrule: True
    threads: 1
    resources:
        runtime=30,
        mem_mb=1000,
        cpus_per_task=1,
    shell:
        "python -m picker imports fetch --entry-json {params.entry:q} --index {params.index} --cache {params.cache:q}"
        " --sha256-policy {params.policy} --out {output} > {log} 2>&1"


rule imports_convert:
    input:
        STAGES.import_source_files,
    output:
        summary=f"{EXTERNAL_DIR}/summary.json",
        policy=f"{EXTERNAL_DIR}/policy.zip",
        npz=f"{EXTERNAL_DIR}/evaluations.npz",
        csv=f"{EXTERNAL_DIR}/evaluations.csv",
    params:
        out=EXTERNAL_DIR,
        entry=STAGES.import_entry_json,
        index=STAGES.import_index,
        tolerance=STAGES.import_tolerance_arg,
        fetched=STAGES.import_fetched_arg,
        episodes=EVAL.episodes,
        eval_seed=EVAL.seed,
    log:
        log_path("imports_convert", "{env}/{name}"),
    benchmark:
        bench_path("imports_convert", "{env}/{name}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=STAGES.import_runtime,
        mem_mb=2000,
        cpus_per_task=1,
    shell:
        "python -m picker imports convert --env {wildcards.env} --entry-json {params.entry:q} --index {params.index}"
        " --out {params.out} --episodes {params.episodes} --eval-seed {params.eval_seed} {params.tolerance} {params.fetched}"
        " --threads {threads} > {log} 2>&1"

# External sub-policy stage: one job per (env, external entry). Verifies the files the config
# names (sha256 before anything is unpickled), converts them to an SB3 2.x policy.zip (+
# normalization.npz) and re-evaluates it; see picker/external/run.py and docs/results-layout.md.

from picker.external.workflow import ExternalStage

# Per-job functions of the import rule (picker/external/workflow.py).
EXTERNAL_STAGE = ExternalStage(
    entries=EXTERNAL,
    specs=SPECS,
    evaluation=EVAL,
    tolerance=(config.get("external") or {}).get("tolerance"),
)


rule import_subpolicy:
    input:
        EXTERNAL_STAGE.source_files,
    output:
        summary=f"{EXTERNAL_DIR}/summary.json",
        policy=f"{EXTERNAL_DIR}/policy.zip",
        npz=f"{EXTERNAL_DIR}/evaluations.npz",
        csv=f"{EXTERNAL_DIR}/evaluations.csv",
    params:
        out=EXTERNAL_DIR,
        entry=EXTERNAL_STAGE.entry_json,
        index=EXTERNAL_STAGE.index,
        tolerance=EXTERNAL_STAGE.tolerance_arg,
        episodes=EVAL["episodes"],
        eval_seed=EVAL.get("seed", 1000000),
    log:
        log_path("import_subpolicy", "{env}/{name}"),
    benchmark:
        bench_path("import_subpolicy", "{env}/{name}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=EXTERNAL_STAGE.runtime,
        mem_mb=2000,
        cpus_per_task=1,
    shell:
        "python -m picker import --env {wildcards.env} --entry-json {params.entry:q} --index {params.index}"
        " --out {params.out} --episodes {params.episodes} --eval-seed {params.eval_seed} {params.tolerance}"
        " --threads {threads} > {log} 2>&1"

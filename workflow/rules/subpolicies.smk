# Sub-policy stage: one job per (env, algo, arch, seed); checkpoints evaluated as they are saved.


rule subpolicies:
    output:
        summary=f"{SUBPOLICY_DIR}/summary.json",
        npz=f"{SUBPOLICY_DIR}/evaluations.npz",
        csv=f"{SUBPOLICY_DIR}/evaluations.csv",
        checkpoints=directory(f"{SUBPOLICY_DIR}/checkpoints"),
    params:
        out=SUBPOLICY_DIR,
        preset=CONFIG.preset,
        budget=CONFIG.budget,
        # the budget's values, not just its name: editing envs/<env>.yaml reruns what it changes
        timesteps=STAGES.train_timesteps,
        every=STAGES.train_checkpoint_every,
        episodes=EVAL.episodes,
        eval_seed=EVAL.seed,
    log:
        log_path("subpolicies", "{env}/{algo}-{arch}/seed{seed}"),
    benchmark:
        bench_path("subpolicies", "{env}/{algo}-{arch}/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: THREADS
    resources:
        runtime=STAGES.train_runtime,
        mem_mb=2000,
        cpus_per_task=THREADS,
    shell:
        "python -m picker subpolicies --env {wildcards.env} --algo {wildcards.algo} --arch {wildcards.arch}"
        " --seed {wildcards.seed} --out {params.out} --preset {params.preset} --budget {params.budget}"
        " --timesteps {params.timesteps} --checkpoint-every {params.every}"
        " --eval-episodes {params.episodes} --eval-seed {params.eval_seed} --threads {threads}"
        " > {log} 2>&1"

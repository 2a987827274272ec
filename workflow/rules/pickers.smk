# Picker stage: one job per (env, scenario, variant, picking term, seed): train the DQN picker,
# write its greedy curve, selection counts, Q-network and final evaluation (picker/pickers/train.py).

# Per-job functions: PICKER_STAGE (scenarios.smk, picker/workflow.py).


rule pickers:
    input:
        scenario=SCENARIO_JSON,
    output:
        final=f"{PICKER_DIR}/final.json",
        summary=f"{PICKER_DIR}/summary.json",
        npz=f"{PICKER_DIR}/evaluations.npz",
        csv=f"{PICKER_DIR}/evaluations.csv",
        selections=f"{PICKER_DIR}/selections.csv",
        qnet=f"{PICKER_DIR}/qnet.pt",
    params:
        out=PICKER_DIR,
        budget=BUDGET,
        # the budget's values, not just its name: editing envs/<env>.yaml reruns what it changes
        timesteps=picker_timesteps,
        eval_every=picker_eval_every,
        update_rule=PICKER_STAGE.update,
        observe=PICKER_STAGE.observe,
        td_update=config["picker"]["td_update"],
        episodes=EVAL["episodes"],
        eval_seed=EVAL.get("seed", 1000000),
        final_episodes=EVAL["final_episodes"],
        final_seed=EVAL.get("final_seed", 2000000),
    log:
        log_path("pickers", "{env}/{scenario}/{variant}/k{term}/seed{seed}"),
    benchmark:
        bench_path("pickers", "{env}/{scenario}/{variant}/k{term}/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: THREADS
    resources:
        runtime=PICKER_STAGE.picker_runtime,
        mem_mb=1500,
        cpus_per_task=THREADS,
    shell:
        "python -m picker pickers --env {wildcards.env} --scenario {input.scenario} --term {wildcards.term}"
        " --update {params.update_rule} --observe {params.observe} --seed {wildcards.seed} --budget {params.budget}"
        " --timesteps {params.timesteps} --eval-every {params.eval_every}"
        " --eval-episodes {params.episodes} --eval-seed {params.eval_seed}"
        " --final-episodes {params.final_episodes} --final-seed {params.final_seed}"
        " --td-update {params.td_update} --threads {threads} --out {params.out} > {log} 2>&1"

# Picker stage: one job per (env, scenario, variant, picking term, seed): train the DQN picker,
# write its greedy curve, selection counts, Q-network, final evaluation and the trace of its first final
# episodes (picker/pickers/train.py).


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
        trace=f"{PICKER_DIR}/trace.npz",
    params:
        out=PICKER_DIR,
        budget=CONFIG.budget,
        # the budget's values, not just its name: editing envs/<env>.yaml reruns what it changes
        timesteps=STAGES.picker_timesteps,
        eval_every=STAGES.picker_eval_every,
        curve=STAGES.picker_curve,
        update_rule=STAGES.update,
        observe=STAGES.observe,
        td_update=CONFIG.td_update,
        episodes=STAGES.picker_eval_episodes,
        eval_seed=EVAL.seed,
        final_episodes=EVAL.final_episodes,
        final_seed=EVAL.final_seed,
        trace_episodes=EVAL.trace_episodes,
    log:
        log_path("pickers", "{env}/{scenario}/{variant}/k{term}/seed{seed}"),
    benchmark:
        bench_path("pickers", "{env}/{scenario}/{variant}/k{term}/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: THREADS
    resources:
        runtime=STAGES.picker_runtime,
        mem_mb=1500,
        cpus_per_task=THREADS,
    shell:
        "python -m picker pickers --env {wildcards.env} --scenario {input.scenario} --term {wildcards.term}"
        " --update {params.update_rule} --observe {params.observe} --seed {wildcards.seed} --budget {params.budget}"
        " --timesteps {params.timesteps} --eval-every {params.eval_every}{params.curve}"
        " --eval-episodes {params.episodes} --eval-seed {params.eval_seed}"
        " --final-episodes {params.final_episodes} --final-seed {params.final_seed}"
        " --trace-episodes {params.trace_episodes} --td-update {params.td_update} --threads {threads} --variant {wildcards.variant} --out {params.out}"
        " > {log} 2>&1"

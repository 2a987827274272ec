# Videos stage (target `videos`; part of the default target when config report.videos is true): the first traced
# final episode of a picker or oracle run, replayed off-screen by `python -m picker watch` (picker/watch/cli.py) into
# an mp4 with a member-coloured banner, its poster frame and a strip of stills. The picker's replay must equal its
# trace.npz step for step, or the job fails and writes nothing.


rule videos_picker:
    input:
        final=f"{PICKER_DIR}/final.json",
        summary=f"{PICKER_DIR}/summary.json",
        trace=f"{PICKER_DIR}/trace.npz",
        scenario=SCENARIO_JSON,
    output:
        video=PICKER_VIDEO,
        extras=[PICKER_VIDEO.replace(".mp4", extra) for extra in VIDEO_EXTRAS],
    params:
        steps=STAGES.video_steps_arg,
    log:
        log_path("videos_picker", "{env}/{scenario}/{variant}/k{term}/seed{seed}"),
    benchmark:
        bench_path("videos_picker", "{env}/{scenario}/{variant}/k{term}/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=2000,
        cpus_per_task=1,
    shell:
        "python -m picker watch $(dirname {input.final}) --episode 0{params.steps} --out {output.video} > {log} 2>&1"


rule videos_oracle:
    input:
        final=f"{ORACLE_DIR}/final.json",
        trace=f"{ORACLE_DIR}/trace.npz",
        scenario=SCENARIO_JSON,
    output:
        video=ORACLE_VIDEO,
        extras=[ORACLE_VIDEO.replace(".mp4", extra) for extra in VIDEO_EXTRAS],
    params:
        steps=STAGES.video_steps_arg,
    log:
        log_path("videos_oracle", "{env}/{scenario}/oracle/seed{seed}"),
    benchmark:
        bench_path("videos_oracle", "{env}/{scenario}/oracle/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=2000,
        cpus_per_task=1,
    shell:
        "python -m picker watch $(dirname {input.final}) --episode 0{params.steps} --out {output.video} > {log} 2>&1"


rule videos:
    input:
        STAGES.video_files(),

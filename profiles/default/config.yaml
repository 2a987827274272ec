# Local runs. Snakemake loads this workflow profile by itself (profiles/default/ beside the
# Snakefile) unless --workflow-profile names another (e.g. profiles/slurm) or `none`.
# Every job's threads, runtime, mem_mb and cpus_per_task come from the rules (picker/workflow.py,
# Stages), so nothing here sizes jobs; this file only says how to run them.
cores: all                    # run independent jobs in parallel, one core each (config `threads: 1`)
rerun-incomplete: true        # a job killed mid-way is rerun (outputs are written atomically anyway)
rerun-triggers: [mtime, params, input, code]
printshellcmds: true
show-failed-logs: true        # print the failing job's log/<rule>/...log
keep-going: false

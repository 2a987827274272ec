# SLURM clusters: snakemake --workflow-profile profiles/slurm [--configfile config/paper.yaml]
# (README, "Paper scale on a cluster"). Needs snakemake-executor-plugin-slurm (>= 2.8).
# Each job is one sbatch allocation sized by its rule: --cpus-per-task = threads,
# --mem = mem_mb, --time = runtime (minutes), all computed from the budget and measured
# throughput in picker/workflow.py (Stages) and picker/resources.py.
executor: slurm
jobs: 100                     # jobs queued or running at once; the DAG has ~500 at paper scale
latency-wait: 60              # shared file systems can show outputs late
rerun-incomplete: true
rerun-triggers: [mtime, params, input, code]
printshellcmds: true
show-failed-logs: true
keep-going: true              # one failed seed should not stop the other jobs
retries: 1                    # resubmit once (node failures, preemption)
default-resources:
  # Set your cluster's partition (and account, if it requires one) here, or per run with
  # --default-resources slurm_partition=<name>. Unset, the plugin uses the cluster's default partition.
  # slurm_partition: <your-partition>
  # slurm_account: <your-account>
  runtime: 30                 # minutes; only for a rule that declares none (every rule here does)
  mem_mb: 2000
  cpus_per_task: 1
# Clusters without accounting (no sacct) need: --slurm-status-command squeue

# The SLURM workflow profile: `snakemake --workflow-profile workflow/profiles/slurm`. Every job
# is an sbatch job (snakemake-executor-plugin-slurm); each rule's mem_mb, runtime and
# cpus_per_task come from workflow/rules/common.smk (RESOURCES). README, "On a SLURM cluster",
# says how a site sets its partition and account without editing this file.
#
# A workflow profile replaces workflow/profiles/default (Snakemake reads one of them): its
# keys are repeated here, except `jobs` (tests/test_slurm_profile.py checks that they agree).
executor: slurm
rerun-incomplete: true
keep-going: false
show-failed-logs: true
printshellcmds: true
# Jobs queued or running at once. The scheduler, not Snakemake, decides how many run.
jobs: 100
# Without accounting (slurmdbd) `sacct` cannot answer, jobs are never seen to end and the
# workflow hangs; `squeue` sees them for the controller's MinJobAge after they end (at least
# 120 s, 300 s on tools/slurm-cluster.sh's cluster). A site with accounting may prefer sacct.
slurm-status-command: squeue
# First status check soon after submitting (the plugin's default waits 40 s); the interval
# then grows by 10 s per poll in which nothing changed, up to 180 s.
slurm-init-seconds-before-status-checks: 5
# The SLURM logs of successful jobs too (.snakemake/slurm_logs/): they name each job's id.
slurm-keep-successful-logs: true
# Each SLURM job costs about 5 s of start-up (its own Snakemake parses the workflow, twice)
# and a status poll before its dependents start (README, "Speed on one node"). A job that
# short-lived rides in the job it follows: a shard's featurize job (about 2 s) in its
# simulate job, a sweep point's evaluation in its learn_point job. Each group is one chain
# per shard or point, so it asks for the cores of one member, and members still run in order.
groups:
  - simulate=shard
  - featurize=shard
  - learn_point=point
  - evaluate_point=point
# NFS attribute caches may show a finished job's outputs late on the submitting host.
latency-wait: 60
default-resources:
  # tools/slurm-cluster.sh's one-node cluster. At a site: --default-resources
  # slurm_partition=<partition> slurm_account=<account> (README, "On a SLURM cluster").
  slurm_partition: local

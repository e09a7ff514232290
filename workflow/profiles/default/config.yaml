# Snakemake's default workflow profile: the command-line defaults of every `snakemake` run of
# this workflow (flags given on the command line win, key by key; `--workflow-profile none`
# ignores this file).
#
# Two jobs at a time, as README's `snakemake -j2`. Change it with `-j N` (which sets the cores
# too; `--cores N` alone would still run at most 2 jobs at a time).
jobs: 2
# After a Ctrl-C or a killed job, rerun what was left incomplete instead of stopping with
# IncompleteFilesException (every output is written to a temporary name first, so nothing
# half-written looks finished; a multi-output job such as `plan` is rerun as a whole).
rerun-incomplete: true
# Stop at the first failed job and show its log.
keep-going: false
show-failed-logs: true
printshellcmds: true

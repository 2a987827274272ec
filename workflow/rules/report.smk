# report stage: the statistics tables -> results/report/ (self-contained HTML, LaTeX bundle, PDF); with
# report.videos, the videos stage's mp4s beside it (results/report/videos/) and their stills in the PDF.
# picker/report/ formats what results/stats/ holds; it recomputes no statistic.


rule report:
    input:
        stats=STATS_JSON,
        tables=[layout.table_path(name) for name in STATS_TABLES],
        config=CONFIG_JSON,
        benchmarks=report_benchmarks,
        logs=report_logs,
        templates=["report/templates/report.html.j2", "report/templates/report.tex.j2"],
        paper=sorted(str(p) for p in Path("data/paper-results").glob("*.csv")),  # the paper's own curves beside ours (Figs. 3-6)
        videos=STAGES.report_videos,
    params:
        videos=STAGES.report_video_args,
    output:
        html=report(
            f"{REPORT_DIR}/report.html",
            caption="../../report/captions/report_html.rst",
            category="Report",
            labels={"output": "HTML report"},
        ),
        pdf=report(
            f"{REPORT_DIR}/report.pdf",
            caption="../../report/captions/report_pdf.rst",
            category="Report",
            labels={"output": "PDF report"},
        ),
        tex=f"{REPORT_DIR}/report.tex",
        tables=directory(f"{REPORT_DIR}/tables"),
        figures=report(
            directory(f"{REPORT_DIR}/figures"),
            patterns=["{name}.png"],
            caption="../../report/captions/figures.rst",
            category="Figures",
            labels={"figure": "{name}"},
        ),
    log:
        "logs/report.log",
    benchmark:
        "benchmarks/report.tsv"
    conda:
        "../envs/picker.yaml"
    threads: 2  # the figures are drawn in this many processes (the same files in any number)
    resources:
        runtime=20,
        mem_mb=3000,
        cpus_per_task=2,
    shell:
        "python -m picker report --stats-dir $(dirname {input.stats}) --config-json {input.config}"
        " --out-dir $(dirname {output.html}) --jobs {threads} --benchmarks {input.benchmarks} --logs {input.logs}{params.videos} > {log} 2>&1"

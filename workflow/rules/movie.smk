# GIFs of chosen snapshot runs (config key movie.runs); linked from the report.

_movie = config.get("movie", {})
MOVIE_RUNS = [(mm(D), f"{f:g}") for D, f in _movie.get("runs", [])]
for _D, _f in MOVIE_RUNS:
    if (_D, _f) not in SNAPSHOT_RUNS:
        raise WorkflowError(f"invalid config: movie.runs has D = {_D} mm, f = {_f} Hz, which is "
                            "not a snapshot run (sweep.snapshot_runs)")
MOVIES = [f"{ROOT}/movies/D{D}mm_f{f}Hz_r0.gif" for D, f in MOVIE_RUNS]


rule movie:
    """The grains cut by the plane y = 0, coloured by speed, one frame per snapshot."""
    input:
        f"{ROOT}/runs/{PROTOCOL}/snap/D{{D}}mm_f{{f}}Hz_r{{r}}/snapshots.nc",
    output:
        gif=f"{ROOT}/movies/D{{D}}mm_f{{f}}Hz_r{{r}}.gif",
        # the report's viewer shows HTML pages, not GIFs: a page with the GIF embedded
        page=report(f"{ROOT}/movies/D{{D}}mm_f{{f}}Hz_r{{r}}.html",
                    caption="../report/movie.rst", category="Movies"),
    params:
        cli=SILOSTUDY,
        max_fps=_movie.get("max_fps", 20.0),
    log:
        f"{ROOT}/logs/movie-D{{D}}mm_f{{f}}Hz_r{{r}}.log",
    benchmark:
        f"{ROOT}/benchmarks/movie-D{{D}}mm_f{{f}}Hz_r{{r}}.tsv"
    conda:
        ENV
    shell:
        ("{params.cli} movie {input} --out {output.gif} --page {output.page} "
         "--max-fps {params.max_fps} > {log} 2>&1")


rule movies:
    """Only the GIFs: snakemake -j2 movies"""
    input:
        MOVIES,

"""The throughput report: sentences and tables that say only what the stored benchmarks hold."""

def test_throughput_sentences_say_only_what_the_benchmark_stored():
    from spt.report.throughput import throughput_levers_md, throughput_single_thread
    assert throughput_single_thread({}) == "" and throughput_levers_md(None) == ""
    bench = {"levers": {"math_attention": {"speedup": 0.6}, "torch_compile": {"speedup": 1.2, "compile_seconds": 50.0}}}
    text = throughput_levers_md(bench)
    assert "0.60×" in text and "after 50 s of compiling" in text and "`torch.compile` — a candidate" in text
    bench["levers"] = {"math_attention": {"speedup": 0.6}, "heads_1": {"speedup": 1.4, "fraction_of_peak": 0.56}}
    text = throughput_levers_md(bench)
    assert "No lever that keeps the model is faster" in text and "different model: 1 head of dimension 64" in text
    assert "1.40× (0.56 of the peak)" in text


def test_the_fraction_of_peak_says_how_far_its_paired_measurements_spread():
    from spt.report.throughput import fraction_spread_md
    assert fraction_spread_md(None) == "" and fraction_spread_md({"fraction_of_peak_repeats": [0.4]}) == ""
    text = fraction_spread_md({"fraction_of_peak_repeats": [0.41, 0.38, 0.47]})
    assert "median of 3 measurements" in text and "from 0.38 to 0.47" in text


def test_a_model_levers_fraction_of_peak_names_its_turns_or_says_it_is_missing():
    from spt.report.throughput import lever_fraction_md
    assert "not measured yet" in lever_fraction_md(None, "heads_2")
    assert "not measured yet" in lever_fraction_md({"levers": {"math_attention": {"speedup": 0.6}}}, "math_attention")
    bench = {"levers": {"heads_2": {"fraction_of_peak": 0.4767, "repeats": 3}, "heads_1": {"fraction_of_peak": 0.59}}}
    assert lever_fraction_md(bench, "heads_2") == "0.48 (the median of 3 turns)"
    assert lever_fraction_md(bench, "heads_1") == "0.59"
    # a benchmark of a profile that already has two heads measured them as the profile, not as a lever
    profile = {"profile_config": {"heads": 2, "ff": 256}, "fraction_of_peak": 0.561,
               "fraction_of_peak_repeats": [0.55, 0.56, 0.58], "levers": {"heads_4": {"fraction_of_peak": 0.41}}}
    assert lever_fraction_md(profile, "heads_2", {"heads": 2}) == \
        "0.56 (as the profile's configuration, the median of 3 paired measurements)"
    assert "not measured yet" in lever_fraction_md(profile, "heads_2", {"heads": 2, "ff": 512})
    assert "not measured yet" in lever_fraction_md(profile, "heads_2")


def test_a_benchmark_reads_as_one_row_per_figure():
    from spt.report.throughput import bench_frame
    df = bench_frame({"result": {"maps_per_s": 138.20794, "levers": {"heads_1": {"speedup": 1.2624}}, "threads": 2},
                      "git_dirty": False})
    assert list(df["figure"]) == ["result / maps_per_s", "result / levers / heads_1 / speedup", "result / threads", "git_dirty"]
    assert list(df["value"]) == ["138.21", "1.26", "2", "False"]


def test_bench_config_says_when_the_profile_changed_since_the_benchmark():
    from spt.bench import PROFILE_FIELDS
    from spt.recipes import make_config
    from spt.report.throughput import bench_config_md
    cfg = make_config("nav", 15, "cpu")
    same = {k: getattr(cfg, k) for k in PROFILE_FIELDS}
    assert "measured before" not in bench_config_md({"profile_config": same}, cfg)
    older = {k: v for k, v in same.items() if k != "attn_bias"}  # a benchmark from before the field existed
    text = bench_config_md({"profile_config": older}, cfg)
    assert f"measured before the profile changed to `attn_bias={cfg.attn_bias}`" in text
    assert "not measured yet" in bench_config_md(None, cfg)


def test_bf16_md_reads_the_benchmark_and_says_when_it_is_missing():
    from spt.report.throughput import bf16_md
    bench = dict(matmul_gflops=135.0, bf16_matmul_gflops=18.6, levers=dict(bf16_autocast=dict(speedup=0.39)))
    assert bf16_md(bench) == ("the benchmark's machine multiplies bf16 matrices at 19 GFLOP/s against 135 fp32 "
                              "(slower: PyTorch finds no fast bf16 matrix unit on this CPU); "
                              "autocast trained at 0.39× the maps/s")
    assert "(faster, but the casts" in bf16_md(dict(bench, bf16_matmul_gflops=360.0))
    assert bf16_md(None) == "not measured yet"


def test_the_baselines_levers_read_as_one_sentence_with_unavailable_levers_named():
    from spt.report.throughput import baseline_levers_md
    assert "not measured yet" in baseline_levers_md(None) and "not measured yet" in baseline_levers_md({"rows": []})
    rows = [dict(model="vin", variant={"q_channels": 10}, lever="torch_compile", map_size=15, batch=32, speedup=1.11,
                 compile_seconds=23.5, plain_fraction_of_peak=0.07, lever_fraction_of_peak=0.078),
            dict(model="gppn", variant={"hidden": 64}, lever="torch_compile", map_size=15, batch=32,
                 error="BackendCompilerFailed: no compiler")]
    text = baseline_levers_md(dict(rows=rows))
    assert "VIN with 10 Q-maps: `torch.compile` of the model 1.11× (after 24 s of compiling; 0.07 → 0.08" in text
    assert "GPPN with 64 hidden channels: `torch.compile` of the model unavailable here (BackendCompilerFailed" in text
    assert "M=15, batch 32" in text and "No lever brings either baseline to 0.4 of the peak" in text
    rows[0]["lever_fraction_of_peak"] = 0.45
    assert "A lever reaches 0.45 of the peak." in baseline_levers_md(dict(rows=rows))


def test_the_authors_widths_fractions_are_read_per_map_size_from_the_planners_benchmark():
    from spt.report.throughput import authors_width_fractions_md
    rows = [dict(model="vin", variant={}, map_size=15, fraction_of_peak=0.418),
            dict(model="gppn", variant={}, map_size=15, fraction_of_peak=0.403),
            dict(model="vin", variant={"q_channels": 10}, map_size=15, fraction_of_peak=0.07),
            dict(model="vin", variant={}, map_size=30, fraction_of_peak=0.443),
            dict(model="gppn", variant={}, map_size=30, fraction_of_peak=0.449),
            dict(model="spt", variant={}, map_size=15)]
    assert authors_width_fractions_md(dict(rows=rows)) == "VIN 0.42 and GPPN 0.40 at navigation M=15, 0.44 and 0.45 at M=30"
    assert "not measured" in authors_width_fractions_md(None)

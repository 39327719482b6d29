//! `slipcert paper` driven through the real binary.

use crate::common::{code, listing, run, stderr, stdout, tmp};

#[test]
fn paper_prints_table2_and_writes_the_figures() {
    let d = tmp("paper");
    let out = d.join("figs");
    let o = run(&["paper", "--out-dir", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let s = stdout(&o);
    for needle in [
        "Table 2",
        "II   e1(800)     -2.9777e-3     -2.98e-3",
        "V    e1(800)     -3.1672e-2     -3.16e-2",
        "e1 min     -8.8453e-2     -8.84e-2",
        "the paper's e2, e3 extremes lie inside the simulated envelope: yes",
        "IV   paper: spins away (no row). simulated: heading error e3",
        "unstable focus",
        "sinc normalized: sin(pi x)/(pi x)",
    ] {
        assert!(s.contains(needle), "missing {needle:?} in\n{s}");
    }
    let files = listing(&out);
    for f in [
        "fig02_reference_inputs.svg",
        "fig03_slip.svg",
        "fig04_sim1_xy.svg",
        "fig05_sim1_theta.svg",
        "fig10_sim4_xy.svg",
        "fig11_sim4_theta.svg",
        "fig12_e1_window.svg",
        "fig13_sim5_xy.svg",
        "fig14_sim5_error.svg",
    ] {
        assert!(files.contains(&f.to_string()), "missing {f} in {files:?}");
    }
    assert!(
        files.iter().all(|f| f.ends_with(".svg")),
        "no temporary files: {files:?}"
    );
    let fig12 = std::fs::read_to_string(out.join("fig12_e1_window.svg")).unwrap();
    assert!(fig12.contains("Figure 12") && fig12.contains("e1 (m)"));
    // Deterministic: a second run writes the same bytes.
    let out2 = d.join("again");
    assert_eq!(
        code(&run(&["paper", "--out-dir", out2.to_str().unwrap()])),
        0
    );
    for f in &files {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(out2.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn paper_with_unusable_out_dir_exits_2() {
    let d = tmp("paper-bad");
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = run(&["paper", "--out-dir", file.join("sub").to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert_eq!(stderr(&o).trim_end().lines().count(), 1);
    assert!(
        stderr(&o).contains("cannot create folder"),
        "{}",
        stderr(&o)
    );
}

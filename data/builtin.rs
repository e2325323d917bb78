// The shipped cases, `(name, JSON text)`, for `include!` by the front ends that build
// them in (the `geardyn` binary); the paths are relative to this file. Every file of
// data/paper, data/experiments and data/systems is listed (tests/cli_ux.rs checks it); a
// short name (`fig04`) is the first entry it matches, so the paper's cases come first.
[
    ("paper/fig03", include_str!("paper/fig03.json")),
    ("paper/fig04", include_str!("paper/fig04.json")),
    ("paper/fig05", include_str!("paper/fig05.json")),
    ("paper/fig06", include_str!("paper/fig06.json")),
    ("paper/fig07", include_str!("paper/fig07.json")),
    ("paper/fig09", include_str!("paper/fig09.json")),
    ("paper/fig10", include_str!("paper/fig10.json")),
    ("paper/fig11", include_str!("paper/fig11.json")),
    ("paper/fig12", include_str!("paper/fig12.json")),
    ("paper/fig13", include_str!("paper/fig13.json")),
    ("paper/fig14", include_str!("paper/fig14.json")),
    ("paper/kappa-quarter/fig10", include_str!("paper/kappa-quarter/fig10.json")),
    ("paper/kappa-quarter/fig11", include_str!("paper/kappa-quarter/fig11.json")),
    ("experiments/kubo", include_str!("experiments/kubo.json")),
    ("experiments/munro-25", include_str!("experiments/munro-25.json")),
    ("experiments/munro-50", include_str!("experiments/munro-50.json")),
    ("experiments/munro-75", include_str!("experiments/munro-75.json")),
    ("experiments/munro-100", include_str!("experiments/munro-100.json")),
    ("systems/asymmetric", include_str!("systems/asymmetric.json")),
    ("systems/contact-ratio", include_str!("systems/contact-ratio.json")),
    ("systems/fig04", include_str!("systems/fig04.json")),
    ("systems/fig11", include_str!("systems/fig11.json")),
    ("systems/two-stage", include_str!("systems/two-stage.json")),
]

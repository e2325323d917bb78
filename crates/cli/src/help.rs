//! The help texts beyond the flags: an example per subcommand, the units, and the list
//! of `--set` names (from the model's own name table, never a copy).

use geardyn_model::{BEARING_NAMES, MESH_NAMES};

/// After the top-level help.
pub(crate) const MAIN: &str = "\
Units: everything is dimensionless as in the paper. W (`omega`) is the mesh frequency
omega_h / omega_n; p is the dynamic transmission error in units of the characteristic
length b_c (b is the half backlash in the same unit); eps is the amplitude of the mesh
stiffness variation; fm, fah are the mean and alternating forces over k_hm b_c.
A CASE is a case file or the name of a built-in case (`geardyn cases`).

Examples:
  geardyn cases
  geardyn jumps fig04 --set eps=0.2
  geardyn paper 4 --out figures/
  geardyn <COMMAND> --help";

/// `geardyn simulate`.
pub(crate) const SIMULATE: &str = "\
Examples:
  geardyn simulate fig04 --set omega=0.9 --set eps=0.2
  geardyn simulate data/paper/fig11.json --set omega=1.3 --periods 4 --out run.json
  geardyn simulate experiments/kubo --set omega=0.8     (a physical case, converted)";

/// `geardyn sweep`.
pub(crate) const SWEEP: &str = "\
Examples:
  geardyn sweep fig04 --set eps=0.2 --from 0.2 --to 2 --step 0.01
  geardyn sweep fig06 --direction down --out down.json";

/// `geardyn branch`.
pub(crate) const BRANCH: &str = "\
Examples:
  geardyn branch fig04 --set eps=0.2 --from 0.2 --to 2
  geardyn branch fig04 --param eps --from 0 --to 0.5 --set omega=0.7";

/// `geardyn jumps`.
pub(crate) const JUMPS: &str = "\
Examples:
  geardyn jumps fig04 --set eps=0.2
  geardyn jumps fig04 --set eps=0.4 --from 0.2 --to 2.0 --cascade 3   (also period 2, 4)
  geardyn jumps fig04 --all-eps --markdown --and fig06 --and fig09";

/// `geardyn floquet-map`.
pub(crate) const FLOQUET_MAP: &str = "\
Axes are NAME:FROM:TO:N (N grid points), as in `chart`.

Examples:
  geardyn floquet-map fig03 --x omega:0.1:3:400 --y eps:0:1:400 --svg map.svg
  geardyn floquet-map fig03 --omega 0.1:3:400 --eps 0:1:400     (the same map)";

/// `geardyn paper`.
pub(crate) const PAPER: &str = "\
The figures' cases are built in: this works from any folder.

Examples:
  geardyn paper 4 --out figures/
  geardyn paper all --out figures/
  geardyn paper 11 --out figures/ --bifurcation 1.2:1.8:0.02";

/// `geardyn chart`.
pub(crate) const CHART: &str = "\
Axes are NAME:FROM:TO:N (N grid points), as in `floquet-map`; NAME:FROM:TO with
--grid NX:NY is the same.

Examples:
  geardyn chart fig04 --x omega:0.2:2:46 --y eps:0:0.5:26 --svg chart.svg
  geardyn chart fig04 --x omega:0.2:2 --y eps:0:0.5 --grid 46:26     (the same chart)
  geardyn chart fig04 --x omega:0.2:2:10 --y eps:0:0.5:4 --shard 1/2 --out part1.json";

/// `geardyn basins`.
pub(crate) const BASINS: &str = "\
Axes are NAME:FROM:TO:N (N grid points), NAME a coordinate of the state: p, dp (3-DOF:
y1, y2, p, dy1, dy2, dp); NAME:FROM:TO takes its count from --grid. The other
coordinates start at their static values; W is the dimensionless mesh frequency.

Examples:
  geardyn basins fig04 --set eps=0.2 --omega 0.7 --svg basins.svg   (window from the branch)
  geardyn basins fig04 --set eps=0.2 --omega 0.7 --x p:0.4:1.6:41 --y dp:-0.06:0.22:41
  geardyn basins fig04 --set eps=0.2 --omega 0.7 --shard 1/2 --out part1.json";

/// `geardyn merge`.
pub(crate) const MERGE: &str = "\
Example:
  geardyn chart fig04 --x omega:0.2:2 --y eps:0:0.5 --shard 1/2 --out a.json
  geardyn chart fig04 --x omega:0.2:2 --y eps:0:0.5 --shard 2/2 --out b.json
  geardyn merge a.json b.json --out chart.json --svg chart.svg";

/// `geardyn cases`.
pub(crate) const CASES: &str = "\
Example:
  geardyn cases
  geardyn simulate fig04          (by short name)
  geardyn simulate paper/fig04    (by full name)";

/// The long help of `--set`: the names of both models.
pub(crate) fn set_help() -> String {
    format!(
        "Override a scalar parameter: NAME=VALUE (repeatable), e.g. --set eps=0.2.\n\n\
         Names of every model: {MESH_NAMES}.\n\
         The rotor-bearing model also has: {BEARING_NAMES}."
    )
}

//! `reproduce yang2016-table4`: track the Table 3 spectrum on all six axes with the final
//! gains of Sec. 6.3 (K_i = K_P = diag(6672), Lambda = diag(20), K_r = diag(15)) under the
//! same reading as the default of `yang2016-gains`: gains through the model inertia,
//! K_r sat(r/phi) with the balance condition phi = K_r / (Lambda M^_ii), controller model
//! offset +25 %, 100 kHz controller, 2 s (last second analysed); Table 4 differences (with
//! the linearized loop's prediction), Figs. 12-13. Computed by
//! [`flexhex::scenario::yang2016_table4`].

use super::Args;
use crate::error::{CliResult, input_err};
use crate::progress::Bar;
use flexhex::scenario::yang2016_table4::{Options, run as table4};
use flexhex_io::output::{to_json, write_json};
use flexhex_io::present::mvs::{print_table4, table4_json, track_svgs};

/// Run the target.
pub fn run(args: &Args) -> CliResult<()> {
    let o = Options::default();
    let r = table4(&o, &Bar::new(true)).map_err(input_err("yang2016-table4"))?;
    let j = table4_json(&o, &r.outcome);
    write_json(&args.out.join("table4.json"), &j)?;
    track_svgs(&args.out, &r, o.sample_rate_hz)?;
    if args.json {
        println!("{}", to_json(&j)?);
    } else {
        print_table4(&r.outcome);
        println!("wrote {}", args.out.display());
    }
    Ok(())
}

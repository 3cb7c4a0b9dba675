//! `flexhex fmu`: the archive holds the FMI 2.0 files, the model description names the
//! variables and the GUID the C source checks, the generated C compiles with
//! `cc -c -std=c99 -Wall -Werror`, the output is reproducible, and bad arguments exit 2 with
//! nothing written. (The FMPy validation and simulation are in `tests/python/test_fmu.py`.)

use crate::common;
use common::{flexhex, tmpdir};
use std::io::Read;
use std::process::Command;

fn entries(path: &std::path::Path) -> Vec<(String, String)> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..z.len())
        .map(|i| {
            let mut f = z.by_index(i).unwrap();
            assert_eq!(f.compression(), zip::CompressionMethod::Deflated);
            let mut s = String::new();
            f.read_to_string(&mut s).unwrap();
            (f.name().to_string(), s)
        })
        .collect()
}

#[test]
fn fmu_zip_has_the_fmi2_files_and_its_c_compiles() {
    let d = tmpdir("fmu-export");
    let fmu = d.join("plant.fmu");
    let (code, out, err) = flexhex(&[
        "fmu",
        "--preset",
        "uw",
        "--rate",
        "5000",
        "--out",
        fmu.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("FMI 2.0 co-simulation source FMU"), "{out}");
    let files = entries(&fmu);
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            "sources/flexhex_plant.c",
            "sources/fmi2Functions.h",
            "sources/fmi2FunctionTypes.h",
            "sources/fmi2TypesPlatform.h"
        ]
    );
    let xml = &files[0].1;
    let c = &files[1].1;
    for key in [
        "fmiVersion=\"2.0\"",
        "<CoSimulation modelIdentifier=\"flexhex_plant\"",
        "<File name=\"flexhex_plant.c\"/>",
        "name=\"fm1\" valueReference=\"0\" causality=\"input\"",
        "name=\"fm6\" valueReference=\"5\" causality=\"input\"",
        "name=\"fb1\" valueReference=\"6\" causality=\"output\"",
        "name=\"acc1\" valueReference=\"12\" causality=\"output\"",
        "name=\"dl6\" valueReference=\"23\" causality=\"output\"",
        "stepSize=\"2e-4\"",
        // fb1 = fm1 - k l1 - b l1': depends on fm1 only; dl has no feedthrough
        "<Unknown index=\"7\" dependencies=\"1\"/>",
        "<Unknown index=\"24\" dependencies=\"\"/>",
    ] {
        assert!(xml.contains(key), "modelDescription.xml lacks {key}");
    }
    let guid = xml
        .split("guid=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    assert_eq!(guid.len(), 38, "{guid}");
    assert!(c.contains(&format!("#define FLEXHEX_FMU_GUID \"{guid}\"")));
    for key in [
        "#define FLEXHEX_FMU_NX 12",
        "#define FLEXHEX_FMU_NU 6",
        "#define FLEXHEX_FMU_NY 18",
        "static const double FLEXHEX_FMU_A[12][12]",
        "static const double FLEXHEX_FMU_D[18][6]",
        "fmi2Status fmi2DoStep(",
    ] {
        assert!(c.contains(key), "C source lacks {key}");
    }
    // compile the sources as shipped
    let src = d.join("sources");
    std::fs::create_dir_all(&src).unwrap();
    for (n, text) in &files[1..] {
        std::fs::write(d.join(n), text).unwrap();
    }
    let out = Command::new("cc")
        .current_dir(&src)
        .args([
            "-c",
            "-std=c99",
            "-Wall",
            "-Werror",
            "flexhex_plant.c",
            "-o",
            "plant.o",
        ])
        .output()
        .expect("cc must be installed");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // reproducible: the same command gives the same bytes
    let fmu2 = d.join("again.fmu");
    let (code, _, err) = flexhex(&[
        "fmu",
        "--preset",
        "uw",
        "--rate",
        "5000",
        "--out",
        fmu2.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(&fmu).unwrap(), std::fs::read(&fmu2).unwrap());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn fmu_bad_arguments_exit_2_and_write_nothing() {
    let d = tmpdir("fmu-bad");
    for (args, want) in [
        (
            vec!["--rate", "5000", "--out", "x.zip"],
            "extension must be .fmu",
        ),
        (
            vec!["--rate=-1", "--out", "x.fmu"],
            "--rate must be positive",
        ),
    ] {
        let out: Vec<String> = args
            .iter()
            .map(|a| {
                if a.starts_with("x.") {
                    d.join(a).to_str().unwrap().to_string()
                } else {
                    a.to_string()
                }
            })
            .collect();
        let mut full = vec!["fmu", "--preset", "uw"];
        full.extend(out.iter().map(String::as_str));
        let (code, _, err) = flexhex(&full);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(want), "want {want:?} in {err}");
    }
    assert!(std::fs::read_dir(&d).unwrap().next().is_none());
    std::fs::remove_dir_all(&d).unwrap();
}

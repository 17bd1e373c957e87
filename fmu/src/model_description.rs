//! `modelDescription.xml` and the GUID, generated from the variable table.
//!
//! The GUID is a hash of the XML text written with an empty `guid` attribute, so any change of
//! the interface (a variable, a unit, a capability, the crate version) changes it, and the
//! binary and the XML can never disagree: `fmi2Instantiate` compares against [`guid`], which is
//! computed from the same table by the same code. The root `modelDescription.xml` of the
//! repository must be byte-identical to [`xml`] (a test checks it); regenerate it with
//! `cargo run --release -p animal_gaits_fmu --bin gen_model_description -- modelDescription.xml`.
//!
//! Element order is the XSD's (`CoSimulation, UnitDefinitions, LogCategories, DefaultExperiment,
//! ModelVariables, ModelStructure`); doubles are written with Rust's shortest round-trip format.

use crate::logging::CATEGORIES;
use crate::variables::{
    self, Causality, Initial, BOOLEAN_VARIABLES, INTEGER_VARIABLES, STRING_VARIABLES, UNITS,
};
use std::fmt::Write as _;
use std::sync::OnceLock;

/// `modelIdentifier`: also the name of the binary, `binaries/linux64/AnimalGaits.so`.
pub const MODEL_IDENTIFIER: &str = "AnimalGaits";
pub const MODEL_NAME: &str = "AnimalGaits";

/// The communication step the FMU is designed for (`DefaultExperiment stepSize`): the
/// controller's base rate, 480 Hz. Co-simulation masters should read it from the XML.
pub const DEFAULT_STEP_SIZE: f64 = 1.0 / animal_gaits::params::PLANT_RATE_HZ;
/// `DefaultExperiment stopTime`: long enough to rise and stand.
pub const DEFAULT_STOP_TIME: f64 = 5.0;

/// The `<CoSimulation>` capability flags. The instance consults the same flags to answer the
/// capability-gated functions, so what is declared is what is implemented.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capabilities {
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

pub const CAPABILITIES: Capabilities = Capabilities {
    // The controller takes any positive step: it is evaluated once per fmi2DoStep.
    can_handle_variable_communication_step_size: true,
    can_interpolate_inputs: false,
    max_output_derivative_order: 0,
    can_run_asynchronuously: false,
    // All state is per instance.
    can_be_instantiated_only_once_per_process: false,
    // Rust's allocator is used; the importer's allocateMemory/freeMemory are never called.
    can_not_use_memory_management_functions: true,
    // The controller is plain data: fmi2GetFMUstate clones it.
    can_get_and_set_fmu_state: true,
    // fmu_state.rs: the instance's values and the controller's run-time state, versioned.
    can_serialize_fmu_state: true,
    provides_directional_derivative: false,
};

const DESCRIPTION: &str = "Animal Gaits quadruped controller (Unitree A1, Aliengo, Laikago) after Kang, Zimmermann \
and Coros (IROS 2021). Inputs: a velocity command and the robot's measured state; outputs: joint torques and \
diagnostics. It rises from the measured pose to the standing pose, then walks with gaits from dog motion capture \
(motion matching) or a fixed trot: a 30 Hz single-rigid-body MPC plans the ground reaction forces and a 120 Hz \
whole-body QP turns them into torques. Outside its envelope (a joint past its limit, the trunk tilted beyond 30 \
degrees, no foot on the ground) it holds and reports `fault`, then rises again.";

/// `generationDateAndTime`: when this interface (the variable table, and so the GUID) was last
/// changed. A fixed value, not the build's clock: the XML, and so the GUID, must be the same for
/// every build of the same source.
pub const GENERATION_DATE_AND_TIME: &str = "2026-12-17T06:00:00Z";

/// The XML text (UTF-8, LF line ends, final newline).
pub fn xml() -> String {
    render(guid())
}

/// The GUID, `{xxxxxxxx-xxxx-8xxx-xxxx-xxxxxxxxxxxx}`: FNV-1a (128 bit) of the XML written with
/// `guid=""`, with the RFC 9562 version-8 ("custom") and variant bits set. Computed once.
pub fn guid() -> &'static str {
    // A fixed-size array, not a String: nothing stays on the heap after the library is unloaded.
    static GUID: OnceLock<[u8; 38]> = OnceLock::new();
    let bytes = GUID.get_or_init(|| format_guid(fnv1a_128(render("").as_bytes())));
    std::str::from_utf8(bytes).unwrap_or("")
}

fn fnv1a_128(data: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    data.iter()
        .fold(OFFSET, |h, &b| (h ^ u128::from(b)).wrapping_mul(PRIME))
}

fn format_guid(hash: u128) -> [u8; 38] {
    let mut b = hash.to_be_bytes();
    b[6] = (b[6] & 0x0f) | 0x80; // version 8
    b[8] = (b[8] & 0x3f) | 0x80; // variant 10
    let hex = |x: &[u8]| x.iter().map(|v| format!("{v:02x}")).collect::<String>();
    let text = format!(
        "{{{}-{}-{}-{}-{}}}",
        hex(&b[0..4]),
        hex(&b[4..6]),
        hex(&b[6..8]),
        hex(&b[8..10]),
        hex(&b[10..16])
    );
    let mut out = [0u8; 38];
    out.copy_from_slice(text.as_bytes());
    out
}

/// Text escaped for a double-quoted XML attribute value.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

fn flag(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

fn render(guid: &str) -> String {
    let mut x = String::with_capacity(32 * 1024);
    // `write!` into a String cannot fail; the results are ignored with `let _`.
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(x, "<!-- GENERATED FILE: do not edit. Generated from fmu/src/variables.rs by fmu/src/bin/gen_model_description.rs. -->");
    let _ = writeln!(x, "<fmiModelDescription");
    let _ = writeln!(x, r#"  fmiVersion="2.0""#);
    let _ = writeln!(x, r#"  modelName="{MODEL_NAME}""#);
    let _ = writeln!(x, r#"  guid="{}""#, escape(guid));
    let _ = writeln!(x, r#"  description="{}""#, escape(DESCRIPTION));
    let _ = writeln!(x, r#"  version="{}""#, env!("CARGO_PKG_VERSION"));
    let _ = writeln!(
        x,
        r#"  generationTool="{} {}""#,
        env!("CARGO_PKG_NAME"),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(x, r#"  generationDateAndTime="{GENERATION_DATE_AND_TIME}""#);
    let _ = writeln!(x, r#"  variableNamingConvention="structured""#);
    let _ = writeln!(x, r#"  numberOfEventIndicators="0">"#);

    let c = CAPABILITIES;
    let _ = writeln!(x, "  <CoSimulation");
    let _ = writeln!(x, r#"    modelIdentifier="{MODEL_IDENTIFIER}""#);
    let attributes = [
        ("needsExecutionTool", flag(false).to_string()),
        (
            "canHandleVariableCommunicationStepSize",
            flag(c.can_handle_variable_communication_step_size).to_string(),
        ),
        (
            "canInterpolateInputs",
            flag(c.can_interpolate_inputs).to_string(),
        ),
        (
            "maxOutputDerivativeOrder",
            c.max_output_derivative_order.to_string(),
        ),
        (
            "canRunAsynchronuously",
            flag(c.can_run_asynchronuously).to_string(),
        ),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            flag(c.can_be_instantiated_only_once_per_process).to_string(),
        ),
        (
            "canNotUseMemoryManagementFunctions",
            flag(c.can_not_use_memory_management_functions).to_string(),
        ),
        (
            "canGetAndSetFMUstate",
            flag(c.can_get_and_set_fmu_state).to_string(),
        ),
        (
            "canSerializeFMUstate",
            flag(c.can_serialize_fmu_state).to_string(),
        ),
        (
            "providesDirectionalDerivative",
            flag(c.provides_directional_derivative).to_string(),
        ),
    ];
    let last = attributes.len() - 1;
    for (i, (name, value)) in attributes.iter().enumerate() {
        let end = if i == last { "/>" } else { "" };
        let _ = writeln!(x, r#"    {name}="{value}"{end}"#);
    }

    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in &UNITS {
        let mut base = String::new();
        for (name, exponent) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
            if exponent != 0 {
                let _ = write!(base, r#" {name}="{exponent}""#);
            }
        }
        let _ = writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#,
            escape(u.name)
        );
    }
    let _ = writeln!(x, "  </UnitDefinitions>");

    let _ = writeln!(x, "  <LogCategories>");
    for (_, name, description) in &CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            name.to_string_lossy(),
            escape(description)
        );
    }
    let _ = writeln!(x, "  </LogCategories>");

    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stopTime="{DEFAULT_STOP_TIME}" stepSize="{DEFAULT_STEP_SIZE}"/>"#
    );

    let _ = writeln!(x, "  <ModelVariables>");
    let mut index = 0;
    let mut outputs = Vec::new();
    for s in variables::real_scalars() {
        index += 1;
        let g = s.group;
        if g.causality == Causality::Output {
            outputs.push(index);
        }
        let mut attributes = String::new();
        let _ = write!(attributes, r#" unit="{}""#, escape(s.unit()));
        if let Some(min) = g.min {
            let _ = write!(attributes, r#" min="{min}""#);
        }
        if let Some(max) = g.max {
            let _ = write!(attributes, r#" max="{max}""#);
        }
        if let Some(start) = s.start() {
            let _ = write!(attributes, r#" start="{start}""#);
        }
        scalar_variable(
            &mut x,
            index,
            &s.name(),
            s.vr(),
            &s.description(),
            g.causality,
            g.variability.as_str(),
        );
        let _ = writeln!(x, "      <Real{attributes}/>");
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    for s in &STRING_VARIABLES {
        index += 1;
        scalar_variable(
            &mut x,
            index,
            s.name,
            s.vr,
            &s.full_description(),
            s.causality,
            s.variability.as_str(),
        );
        let _ = writeln!(x, r#"      <String start="{}"/>"#, escape(s.start));
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    for v in &INTEGER_VARIABLES {
        index += 1;
        outputs.push(index);
        scalar_variable(
            &mut x,
            index,
            v.name,
            v.vr,
            &variables::integer_description(v),
            Causality::Output,
            variables::Variability::Discrete.as_str(),
        );
        let _ = writeln!(x, "      <Integer/>");
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    for v in &BOOLEAN_VARIABLES {
        index += 1;
        scalar_variable(
            &mut x,
            index,
            v.name,
            v.vr,
            v.description,
            Causality::Parameter,
            variables::Variability::Fixed.as_str(),
        );
        let _ = writeln!(x, r#"      <Boolean start="{}"/>"#, flag(v.start));
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");

    // Outputs are computed in fmi2DoStep from the inputs at its currentCommunicationPoint, so no
    // output depends directly on an input at the same communication point: dependencies="".
    // During initialization they are zero (no step yet), so they depend on nothing there either.
    let _ = writeln!(x, "  <ModelStructure>");
    let _ = writeln!(x, "    <Outputs>");
    for i in &outputs {
        let _ = writeln!(x, r#"      <Unknown index="{i}" dependencies=""/>"#);
    }
    let _ = writeln!(x, "    </Outputs>");
    let _ = writeln!(x, "    <InitialUnknowns>");
    for i in &outputs {
        let _ = writeln!(x, r#"      <Unknown index="{i}" dependencies=""/>"#);
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

fn scalar_variable(
    x: &mut String,
    index: usize,
    name: &str,
    vr: u32,
    description: &str,
    causality: Causality,
    variability: &str,
) {
    let initial = Initial::of(causality)
        .as_str()
        .map(|i| format!(r#" initial="{i}""#))
        .unwrap_or_default();
    let _ = writeln!(x, "    <!-- index {index} -->");
    let _ = writeln!(
        x,
        r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{}" variability="{variability}"{initial}>"#,
        escape(name),
        escape(description),
        causality.as_str()
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{vr, REAL_GROUPS};
    use std::path::Path;

    #[test]
    fn root_model_description_is_the_generated_one() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription.xml");
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == xml(),
            "{} is not byte-identical to the XML generated from fmu/src/variables.rs; regenerate it with \
             `cargo run --release -p animal_gaits_fmu --bin gen_model_description -- modelDescription.xml`",
            path.display()
        );
    }

    #[test]
    fn guid_is_deterministic_and_well_formed() {
        let g = guid();
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}'));
        assert_eq!(&g[15..16], "8", "version nibble");
        assert_eq!(format_guid(fnv1a_128(render("").as_bytes())), g.as_bytes());
        assert!(xml().contains(&format!("guid=\"{g}\"")));
        // FNV-1a 128 test vector (empty input = offset basis).
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    }

    #[test]
    fn xml_structure_matches_the_table() {
        let text = xml();
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
        assert_eq!(
            root.attribute("variableNamingConvention"),
            Some("structured")
        );
        let children: Vec<&str> = root
            .children()
            .filter(|n| n.is_element())
            .map(|n| n.tag_name().name())
            .collect();
        assert_eq!(
            children,
            [
                "CoSimulation",
                "UnitDefinitions",
                "LogCategories",
                "DefaultExperiment",
                "ModelVariables",
                "ModelStructure"
            ]
        );
        let vars: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("ScalarVariable"))
            .collect();
        assert_eq!(
            vars.len(),
            vr::N_REALS + vr::N_STRINGS + vr::N_INTEGERS + vr::N_BOOLEANS
        );
        let n_outputs: usize = REAL_GROUPS
            .iter()
            .filter(|g| g.causality == Causality::Output)
            .map(|g| g.len as usize)
            .sum::<usize>()
            + vr::N_INTEGERS;
        let outputs: Vec<usize> = doc
            .descendants()
            .filter(|n| n.has_tag_name("Outputs"))
            .flat_map(|o| {
                o.children()
                    .filter(|n| n.is_element())
                    .map(|u| u.attribute("index").unwrap().parse().unwrap())
            })
            .collect();
        assert_eq!(outputs.len(), n_outputs);
        assert!(n_outputs > 12, "the torques and the diagnostics");
        for i in outputs {
            let v = vars[i - 1];
            assert_eq!(v.attribute("causality"), Some("output"));
        }
        assert!(vars.iter().any(|v| v.attribute("name") == Some("tau[12]")));
        for v in &vars {
            assert!(v.attribute("description").is_some_and(|d| !d.is_empty()));
            let typed = v.children().find(|n| n.is_element()).unwrap();
            if typed.has_tag_name("Real") {
                assert!(typed.attribute("unit").is_some(), "every Real has a unit");
            }
            if v.attribute("causality") == Some("input") {
                assert_eq!(v.attribute("initial"), None, "no initial on inputs");
                assert!(typed.attribute("start").is_some(), "inputs need a start");
            }
        }
        let quat1 = vars
            .iter()
            .find(|v| v.attribute("name") == Some("base.quat[1]"))
            .unwrap();
        assert_eq!(
            quat1
                .children()
                .find(|n| n.is_element())
                .unwrap()
                .attribute("start"),
            Some("1")
        );
    }

    #[test]
    fn step_size_round_trips() {
        let text = xml();
        let start = text.find("stepSize=\"").unwrap() + 10;
        let end = start + text[start..].find('"').unwrap();
        assert_eq!(text[start..end].parse::<f64>().unwrap(), DEFAULT_STEP_SIZE);
    }
}

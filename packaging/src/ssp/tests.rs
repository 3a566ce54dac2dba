//! Tests of the SSP writer: the wiring, the SSD and SSV trees, the archive.

use super::*;
use model_description::{DefaultExperiment as Dex, ModelStructure};
use quick_xml::XmlVersion;
use quick_xml::events::Event;

fn plant() -> Component<'static> {
    Component {
        name: "plant",
        info: fmu_plant::variables::info(),
    }
}

fn controller() -> Component<'static> {
    Component {
        name: "controller",
        info: fmu_controller::variables::info(),
    }
}

const SYSTEM: SystemInfo<'static> = SystemInfo {
    name: "Test",
    description: "test system",
    parameter_set: "paper",
    parameter_source: "resources/paper.ssv",
    license: "MIT",
};

/// (element name, attributes) of every start/empty element of a document.
fn elements(xml: &str) -> Vec<(String, BTreeMap<String, String>)> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.expect("attribute");
                        (
                            a.key.into_inner().to_owned(),
                            a.normalized_value(XmlVersion::Implicit1_0)
                                .unwrap()
                                .into_owned(),
                        )
                    })
                    .collect();
                out.push((e.name().into_inner().to_owned(), attrs));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

#[test]
fn the_loop_is_20_states_one_way_and_3_torques_back() {
    let wiring = connections(&[plant(), controller()]).unwrap();
    let forward: Vec<_> = wiring.iter().filter(|w| w.from == "plant").collect();
    let back: Vec<_> = wiring.iter().filter(|w| w.from == "controller").collect();
    assert_eq!(forward.len(), 20);
    assert_eq!(back.len(), 3);
    assert!(forward.iter().all(|w| w.to == "controller"));
    assert!(back.iter().all(|w| w.to == "plant"));
    let names: Vec<_> = back.iter().map(|w| w.name).collect();
    assert_eq!(names, ["tau0", "tau_m1", "tau_m2"]);
    // The 20 forward ones are exactly the plant's states: the continuous outputs the
    // controller declares as inputs (its inputs start with the 20 states).
    let states: Vec<_> = fmu_controller::variables::info().variables[..20]
        .iter()
        .map(|v| v.name)
        .collect();
    let fwd: Vec<_> = forward.iter().map(|w| w.name).collect();
    assert_eq!(fwd, states);
}

#[test]
fn ssd_lists_the_connections_and_a_connector_at_each_end() {
    let xml = to_xml(&system_structure(&SYSTEM, &[plant(), controller()]).unwrap()).unwrap();
    let els = elements(&xml);
    assert_eq!(els[0].0, "ssd:SystemStructureDescription");
    assert_eq!(els[0].1["xmlns:ssd"], NS_SSD);
    assert_eq!(els[0].1["version"], "1.0");
    let mut connectors: BTreeMap<(String, String), (String, String)> = BTreeMap::new();
    let mut component = String::new();
    let mut units = BTreeSet::new();
    let mut connections = Vec::new();
    let mut current: Option<(String, String)> = None;
    for (name, a) in &els {
        match name.as_str() {
            "ssd:Component" => component = a["name"].clone(),
            "ssd:Connector" => {
                current = Some((component.clone(), a["name"].clone()));
                connectors.insert(current.clone().unwrap(), (a["kind"].clone(), String::new()));
            }
            "ssc:Real" => {
                let key = current.take().expect("ssc:Real inside a connector");
                connectors.get_mut(&key).unwrap().1 = a.get("unit").cloned().unwrap_or_default();
            }
            "ssc:Unit" => {
                units.insert(a["name"].clone());
            }
            "ssd:Connection" => connections.push(a.clone()),
            _ => {}
        }
    }
    assert_eq!(connections.len(), 23);
    assert_eq!(connectors.len(), 46, "one connector per connection end");
    for c in &connections {
        assert_eq!(c["startConnector"], c["endConnector"], "wired by name");
        let start = &connectors[&(c["startElement"].clone(), c["startConnector"].clone())];
        let end = &connectors[&(c["endElement"].clone(), c["endConnector"].clone())];
        assert_eq!((start.0.as_str(), end.0.as_str()), ("output", "input"));
        assert_eq!(start.1, end.1, "unit of {}", c["startConnector"]);
        assert!(units.contains(&start.1), "unit {} declared", start.1);
    }
    let sources: Vec<_> = els
        .iter()
        .filter(|(n, _)| n == "ssd:Component")
        .map(|(_, a)| (a["name"].as_str(), a["source"].as_str()))
        .collect();
    assert_eq!(
        sources,
        [
            ("plant", "resources/FlexibleSpaceRobot.fmu"),
            ("controller", "resources/IfsmController.fmu")
        ]
    );
    let bindings = els.iter().filter(|(n, _)| n == "ssd:ParameterBinding");
    assert!(
        bindings.clone().count() == 2
            && bindings
                .into_iter()
                .all(|(_, a)| a["source"] == "resources/paper.ssv")
    );
}

#[test]
fn ssv_holds_every_parameter_at_its_start_value() {
    let xml = to_xml(&parameter_values(&SYSTEM, &[plant(), controller()]).unwrap()).unwrap();
    let els = elements(&xml);
    assert_eq!(els[0].0, "ssv:ParameterSet");
    assert_eq!(els[0].1["name"], "paper");
    let mut written: BTreeMap<String, (String, String)> = BTreeMap::new();
    let mut name = String::new();
    for (el, a) in &els {
        match el.as_str() {
            "ssv:Parameter" => name = a["name"].clone(),
            "ssv:Real" | "ssv:Integer" | "ssv:Boolean" => {
                written.insert(name.clone(), (el.clone(), a["value"].clone()));
            }
            _ => {}
        }
    }
    let mut expected = 0;
    for c in [plant(), controller()] {
        for v in c
            .info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
        {
            expected += 1;
            let (el, text) = &written[v.name];
            match v.kind {
                Kind::Real { start, .. } => {
                    assert_eq!(el, "ssv:Real");
                    assert_eq!(text.parse::<f64>().unwrap(), start.unwrap(), "{}", v.name);
                }
                Kind::Integer { start } | Kind::Enumeration { start, .. } => {
                    assert_eq!(el, "ssv:Integer");
                    assert_eq!(text.parse::<i32>().unwrap(), start.unwrap(), "{}", v.name);
                }
                Kind::Boolean { start } => {
                    assert_eq!(el, "ssv:Boolean");
                    assert_eq!(text.parse::<bool>().unwrap(), start.unwrap(), "{}", v.name);
                }
            }
        }
    }
    assert_eq!(written.len(), expected);
    // The paper's scenario: controller mode IFSM (item value 1 of Mode).
    let modes = fmu_controller::variables::info().enumerations;
    let mode = modes.iter().find(|e| e.name == "Mode").unwrap();
    let ifsm = mode.items.iter().find(|m| m.0 == "IFSM").unwrap().1;
    assert_eq!(written["mode"], ("ssv:Integer".into(), ifsm.to_string()));
}

static A: [Variable; 2] = [
    Variable::real("x", 0, "x")
        .output(model_description::Initial::Exact)
        .with_unit("m")
        .with_start(0.0),
    Variable::real("k", 1, "k")
        .parameter()
        .with_unit("N/m")
        .with_start(1.0),
];
static B_RAD: [Variable; 2] = [
    Variable::real("x", 0, "x")
        .input()
        .with_unit("rad")
        .with_start(0.0),
    Variable::real("k", 1, "k")
        .parameter()
        .with_unit("N/m")
        .with_start(1.0),
];

fn info(variables: &'static [Variable]) -> ModelInfo {
    ModelInfo {
        model_name: "T",
        model_identifier: "T",
        description: "t",
        author: "t",
        version: "1",
        license: "MIT",
        model_exchange: false,
        directional_derivatives: false,
        n_states: 0,
        n_event_indicators: 0,
        variables,
        enumerations: &[],
        structure: ModelStructure::default(),
        default_experiment: Dex {
            start_time: 0.0,
            stop_time: 1.0,
            tolerance: 1e-6,
            step_size: 1e-3,
        },
    }
}

#[test]
fn the_rule_rejects_unit_mismatch_double_feeds_and_shared_parameters() {
    let (a, b) = (info(&A), info(&B_RAD));
    let err = connections(&[
        Component {
            name: "a",
            info: &a,
        },
        Component {
            name: "b",
            info: &b,
        },
    ])
    .unwrap_err();
    assert!(err.contains("a.x") && err.contains("unit"), "{err}");
    // Two sources of x for one input.
    let c = Component {
        name: "c",
        info: &a,
    };
    let d = Component {
        name: "d",
        info: &a,
    };
    static SINK: [Variable; 1] = [Variable::real("x", 0, "x")
        .input()
        .with_unit("m")
        .with_start(0.0)];
    let sink = info(&SINK);
    let err = connections(&[
        c,
        d,
        Component {
            name: "s",
            info: &sink,
        },
    ])
    .unwrap_err();
    assert!(err.contains("s.x") && err.contains("both"), "{err}");
    // k is a parameter of both a and b.
    let err = parameter_values(
        &SYSTEM,
        &[
            c,
            Component {
                name: "b",
                info: &b,
            },
        ],
    )
    .unwrap_err();
    assert!(err.contains("parameter k"), "{err}");
    // The real FMUs share none.
    assert!(parameter_values(&SYSTEM, &[plant(), controller()]).is_ok());
}

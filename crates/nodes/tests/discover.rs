//! Plug and play on the simulated bus: drives booted unconfigured with the
//! identity and mates of a known assembly are found, numbered in chain
//! order, and named as that assembly; each kind of bad bus is refused with
//! its own error and leaves every drive unconfigured.

use mrr_canopen::lss::Address;
use mrr_canopen::od::entries::{IDENTITY, MATED_PORT_INPUT};
use mrr_nodes::DriveNode;
use mrr_nodes::discover::{DiscoverConfig, DiscoverError, discover, unconfigured_drives};
use mrr_nodes::drive_bus::DriveBus;

fn drives(assembly: &str, serials: &[u32]) -> Vec<DriveNode> {
    let cat = mrr_catalog::embedded().unwrap();
    unconfigured_drives(&cat, assembly, serials).unwrap()
}

fn run(
    drives: Vec<DriveNode>,
    base: u8,
) -> (
    DriveBus,
    Result<mrr_nodes::discover::Discovery, DiscoverError>,
) {
    let cat = mrr_catalog::embedded().unwrap();
    let mut bus = DriveBus::new(drives, 1e6, 1);
    let cfg = DiscoverConfig {
        base_id: base,
        ..DiscoverConfig::default()
    };
    let r = discover(&mut bus, &cat, &cfg);
    (bus, r)
}

/// Let the bus run a little (NMT resets take effect on arrival).
fn settle(bus: &mut DriveBus) {
    use mrr_canopen::transport::CanBus as _;
    while let Ok(mrr_canopen::transport::Received::Frame(_)) =
        bus.recv(std::time::Duration::from_millis(5))
    {}
}

fn address(d: &DriveNode) -> Address {
    d.lss.address()
}

#[test]
fn discovery_returns_the_assembly_the_drives_were_started_with() {
    let cat = mrr_catalog::embedded().unwrap();
    for name in ["puma", "scara", "puma6", "esi-config1", "thesis:AR-RA-AA"] {
        let expected = mrr_assembly::resolve(&cat, name).unwrap();
        let model = mrr_kinematics::Model::new(&expected).unwrap();
        let n = model.dof();
        // Serials descending along the chain, so the scan's order (by
        // address) differs from the chain's and the renumbering is tested.
        let serials: Vec<u32> = (0..n as u32).map(|i| 100 - 7 * i).collect();
        let (mut bus, r) = run(drives(name, &serials), 1);
        let d = r.unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(d.assembly, expected.id, "{name}");
        settle(&mut bus);
        for (k, node) in d.nodes.iter().enumerate() {
            assert_eq!(node.node_id, k as u8 + 1, "{name}");
            assert_eq!(node.serial, serials[k], "{name}: chain order");
            assert_eq!(node.module, model.joints[k].module, "{name}");
            // The drive itself took that id.
            let drive = bus
                .drives
                .iter()
                .find(|x| address(x).serial == node.serial)
                .unwrap();
            assert_eq!(
                drive.node, node.node_id,
                "{name}: drive with serial {}",
                node.serial
            );
        }
    }
}

#[test]
fn node_ids_start_at_the_base_id() {
    let (mut bus, r) = run(drives("puma", &[1, 2, 3]), 20);
    let d = r.unwrap();
    settle(&mut bus);
    let ids: Vec<u8> = d.nodes.iter().map(|n| n.node_id).collect();
    assert_eq!(ids, [20, 21, 22]);
    let mut on_bus: Vec<u8> = bus.drives.iter().map(|d| d.node).collect();
    on_bus.sort_unstable();
    assert_eq!(on_bus, [20, 21, 22]);
    // Identity as the drives' own dictionaries hold it.
    for n in &d.nodes {
        let drive = bus.drives.iter().find(|x| x.node == n.node_id).unwrap();
        assert_eq!(drive.od.value(IDENTITY[2]), Some(n.product_code));
    }
}

fn assert_all_unconfigured(bus: &mut DriveBus) {
    settle(bus);
    for d in &bus.drives {
        assert!(
            !d.configured(),
            "drive with serial {} left with node id {}",
            address(d).serial,
            d.node
        );
    }
}

#[test]
fn an_empty_bus_finds_no_node() {
    let (_, r) = run(Vec::new(), 1);
    assert!(matches!(r, Err(DiscoverError::NoNodes { .. })), "{r:?}");
}

#[test]
fn two_nodes_with_one_serial_are_refused() {
    let (mut bus, r) = run(drives("puma", &[5, 5, 6]), 1);
    let e = r.unwrap_err();
    assert!(
        matches!(e, DiscoverError::DuplicateSerial { serial: 5, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("serial number 5"), "{e}");
    assert_all_unconfigured(&mut bus);
}

#[test]
fn an_unknown_product_code_is_refused() {
    let mut ds = drives("puma", &[1, 2, 3]);
    let a = Address {
        product: 12345,
        ..address(&ds[1])
    };
    ds[1] = ds[1].clone().with_identity(a).unconfigured();
    let (mut bus, r) = run(ds, 1);
    let e = r.unwrap_err();
    assert!(
        matches!(
            e,
            DiscoverError::UnknownProduct {
                serial: 2,
                code: 12345
            }
        ),
        "{e}"
    );
    assert_all_unconfigured(&mut bus);
}

#[test]
fn mates_that_are_not_a_chain_are_refused() {
    let mut ds = drives("puma", &[1, 2, 3]);
    // The elbow's drive says nothing is on its input side: two chains.
    ds[2].od.set_value(MATED_PORT_INPUT[1], 0);
    let (mut bus, r) = run(ds, 1);
    let e = r.unwrap_err();
    assert!(matches!(e, DiscoverError::NotAChain { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("2 drives have no drive on their input side"),
        "{e}"
    );
    assert_all_unconfigured(&mut bus);
    // A drive missing from the bus: its neighbour names it.
    let mut ds = drives("puma", &[1, 2, 3]);
    ds.pop();
    let (_, r) = run(ds, 1);
    let e = r.unwrap_err();
    assert!(
        e.to_string()
            .contains("names serial 3 on its output side, which is not on the bus"),
        "{e}"
    );
}

#[test]
fn a_node_that_stops_answering_names_the_step_and_the_timeout() {
    let mut bus = DriveBus::new(drives("puma", &[1, 2, 3]), 1e6, 1);
    for k in 0..3 {
        bus.silence_at(k, 0.05);
    }
    let cat = mrr_catalog::embedded().unwrap();
    let e = discover(&mut bus, &cat, &DiscoverConfig::default()).unwrap_err();
    assert!(matches!(e, DiscoverError::Silent { .. }), "{e}");
    let s = e.to_string();
    // Which part's confirmation went unanswered depends on how far the
    // scan got by 0.05 s; the step and the timeout are named.
    let timeout = format!("{} s", DiscoverConfig::default().timeout.as_secs_f64());
    assert!(
        s.contains("LSS fastscan confirmation of the") && s.contains(&timeout),
        "{s}"
    );
}

#[test]
fn a_node_that_answers_lss_but_not_sdo_is_refused() {
    let mut ds = drives("puma", &[1, 2, 3]);
    ds[0] = ds[0].clone().without_sdo();
    let (mut bus, r) = run(ds, 1);
    let e = r.unwrap_err();
    assert!(matches!(e, DiscoverError::NoSdo { serial: 1, .. }), "{e}");
    assert!(e.to_string().contains("answers LSS but not SDO"), "{e}");
    assert_all_unconfigured(&mut bus);
}

#[test]
fn joints_no_layout_has_are_refused() {
    // The waist's drive claims to be the medium module: its output and
    // the next medium joint's input are one interface (csf40), a direct
    // mate, but no layout has medium, medium, small on these ports.
    let mut ds = drives("puma", &[1, 2, 3]);
    let a = Address {
        product: mrr_nodes::identity::product_code("medium"),
        ..address(&ds[0])
    };
    ds[0] = ds[0].clone().with_identity(a).unconfigured();
    let (mut bus, r) = run(ds, 1);
    let e = r.unwrap_err();
    assert!(matches!(e, DiscoverError::NoAssembly { .. }), "{e}");
    assert!(e.to_string().contains("medium.medium.small"), "{e}");
    assert_all_unconfigured(&mut bus);
}

#[test]
fn mates_that_no_tube_joins_are_refused_naming_both_ports() {
    // The waist's drive claims to be the smallest module: its csf32
    // output cannot reach the medium joint's csf40 input (the catalog's
    // tubes go from csf50 to csf40 and from csf40 to csf32).
    let mut ds = drives("puma", &[1, 2, 3]);
    let a = Address {
        product: mrr_nodes::identity::product_code("small"),
        ..address(&ds[0])
    };
    ds[0] = ds[0].clone().with_identity(a).unconfigured();
    let (mut bus, r) = run(ds, 1);
    let e = r.unwrap_err();
    assert!(matches!(e, DiscoverError::NoTube { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("node 1's A output (csf32) and node 2's R input (csf40)")
            && text.contains("no tube of the catalog joins csf32 to csf40"),
        "{text}"
    );
    assert_all_unconfigured(&mut bus);
}

#[test]
fn the_eds_documents_the_mated_ports_and_names_the_module() {
    let cat = mrr_catalog::embedded().unwrap();
    let spec = cat.module("small").unwrap().joint.as_ref().unwrap();
    let eds = mrr_nodes::drive_eds(1, "small", spec);
    for want in [
        "[ManufacturerObjects]\nSupportedObjects=2\n1=0x2100\n2=0x2101",
        "[2100]\nParameterName=Mated port, input side",
        "[2101sub1]\nParameterName=Neighbour serial number",
        "[2100sub4]\nParameterName=Key twist, deg\nObjectType=0x7\nDataType=0x0006",
        // FNV-1a of "small", the product code.
        "[1018sub2]\nParameterName=Product code\nObjectType=0x7\nDataType=0x0007\nAccessType=ro\nDefaultValue=0xA2C4F48C",
    ] {
        assert!(eds.contains(want), "missing {want:?} in\n{eds}");
    }
}

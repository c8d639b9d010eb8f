//! An enumeration declared once, as a Rust enum in a unit's parameter table, becomes the
//! description's `SimpleType` and an `Enumeration` variable, is set and read through the
//! Integer calls by item value, and a value no item has is refused with fmi2Error naming the
//! variable, the value and the items.

use fmi2::parameter::Parameter;
use fmi2::status::Status;
use fmi2::{Model, StepError, UnitInfo, Variable};
use serde::{Deserialize, Serialize};

fmi2::enumeration! {
    #[derive(Default)]
    enum Gear: "Gear", "Gearbox range" {
        #[default]
        Low = 1 => "low", "For torque",
        High = 4 => "high", "For speed",
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct Params {
    gear: Gear,
    ratio: f64,
}

type P = Parameter<Params>;

#[rustfmt::skip]
const PARAMETERS: [P; 2] = [
    P::enumeration::<Gear>("gear", "Gear the box runs in", |p| &mut p.gear).tunable(),
    P::real("ratio", "1", "Reduction", (1.0, 100.0), |p| &mut p.ratio),
];

#[derive(Debug, Clone, Serialize, Deserialize)]
struct Gearbox {
    params: Params,
    /// What the box engaged at the last step: an enumeration output.
    engaged: Gear,
}

impl Model for Gearbox {
    type Config = Params;

    const INFO: UnitInfo = UnitInfo {
        model_name: "gearbox",
        model_identifier: "gearbox",
        description: "A gearbox with two ranges",
        default_start: 0.0,
        default_stop: 1.0,
        default_step: 1e-3,
    };

    fn new(config: &Params) -> Result<Self, String> {
        fmi2::parameter::check(&PARAMETERS, config)?;
        Ok(Gearbox {
            params: *config,
            engaged: config.gear,
        })
    }

    fn variables(_config: &Params) -> Vec<Variable<Self>> {
        let mut v = vec![Variable::enumeration_output(
            "engaged",
            "Gear engaged at the last step",
            |m: &mut Gearbox| &mut m.engaged,
        )];
        v.extend(fmi2::parameter::variables(
            &PARAMETERS,
            |m: &mut Gearbox| &mut m.params,
        ));
        v
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        Ok(())
    }

    fn internal_step(&self) -> f64 {
        1e-3
    }

    fn calculate_outputs(&mut self) {}

    fn do_step(&mut self, _time: f64, _step: f64) -> Result<(), StepError> {
        self.engaged = self.params.gear;
        Ok(())
    }
}

fn config() -> Params {
    Params {
        gear: Gear::Low,
        ratio: 20.0,
    }
}

#[test]
fn the_declaration_becomes_the_type_definition_and_an_enumeration_variable() {
    let xml = fmi2::describe_config::<Gearbox>(&config(), &[])
        .expect("valid")
        .to_xml();
    let types = "  <TypeDefinitions>\n    \
                 <SimpleType name=\"Gear\" description=\"Gearbox range\">\n      \
                 <Enumeration>\n        \
                 <Item name=\"low\" value=\"1\" description=\"For torque\"/>\n        \
                 <Item name=\"high\" value=\"4\" description=\"For speed\"/>\n      \
                 </Enumeration>\n    \
                 </SimpleType>\n  \
                 </TypeDefinitions>\n";
    assert!(xml.contains(types), "{xml}");
    // XSD order: after UnitDefinitions, before LogCategories.
    let at = |tag: &str| {
        xml.find(tag)
            .unwrap_or_else(|| panic!("{tag} missing: {xml}"))
    };
    assert!(at("<UnitDefinitions") < at("<TypeDefinitions"));
    assert!(at("<TypeDefinitions") < at("<LogCategories"));
    // One type for the two variables of that type.
    assert_eq!(xml.matches("<SimpleType").count(), 1);
    // The parameter carries its start as the item value, the output none.
    assert!(
        xml.contains(
            "name=\"gear\" valueReference=\"1\" description=\"Gear the box runs in\" \
             causality=\"parameter\" variability=\"tunable\" initial=\"exact\">\n      \
             <Enumeration declaredType=\"Gear\" start=\"1\"/>"
        ),
        "{xml}"
    );
    assert!(
        xml.contains("initial=\"calculated\">\n      <Enumeration declaredType=\"Gear\"/>"),
        "{xml}"
    );
    // The reference in the docs lists the items as the range.
    let doc = fmi2::parameter::markdown(&PARAMETERS);
    assert!(
        doc.contains("| `gear` | — | 1 (`low`) | 1 `low`, 4 `high` | yes | Gear the box runs in |"),
        "{doc}"
    );
}

#[test]
fn an_item_value_is_taken_through_set_integer_and_any_other_refused() {
    let (engaged, gear) = (0, 1);
    let mut instance = fmi2::testing::started::<Gearbox>(&config(), |_| {}).expect("valid");
    // Tunable: set between steps, by the item's value.
    instance.set(&[gear], &[4]).expect("an item's value");
    let mut got = [0];
    instance.get(&[gear], &mut got).expect("reads");
    assert_eq!(got, [4]);
    instance.do_step(0.0, 1e-3).expect("steps");
    instance
        .get(&[engaged], &mut got)
        .expect("reads the output");
    assert_eq!(got, [4], "the output is the variant's value");
    let fail = instance.set(&[gear], &[2]).unwrap_err();
    assert_eq!(fail.status, Status::Error);
    assert_eq!(
        fail.message,
        "fmi2SetInteger: 'gear' = 2 is not an item of the enumeration Gear; the items are \
         1 (low), 4 (high); value not applied"
    );
    instance.get(&[gear], &mut got).expect("reads");
    assert_eq!(got, [4], "the refused value changed nothing");
    let fail = instance.set(&[gear], &[2.0]).unwrap_err();
    assert!(fail.message.contains("is not Real"), "{}", fail.message);
    // The table refuses the same value where a scenario gives it.
    assert_eq!(
        PARAMETERS[0].check(2.0).unwrap_err().to_string(),
        "parameter gear = 2 is not an item of the enumeration Gear; the items are 1 (low), 4 (high)"
    );
    assert_eq!(PARAMETERS[0].check(4.0), Ok(()));
}

//! The CiA 402 drive state machine: statusword decoding, controlword
//! commands, and the drive-side transitions with quick stop, fault and
//! fault reset (on the rising edge of controlword bit 7).

/// Drive states and their statusword patterns `(mask, value)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum State {
    /// Not ready to switch on (0x4F, 0x00).
    NotReadyToSwitchOn,
    /// Switch on disabled (0x4F, 0x40).
    SwitchOnDisabled,
    /// Ready to switch on (0x6F, 0x21).
    ReadyToSwitchOn,
    /// Switched on (0x6F, 0x23).
    SwitchedOn,
    /// Operation enabled (0x6F, 0x27).
    OperationEnabled,
    /// Quick stop active (0x6F, 0x07).
    QuickStopActive,
    /// Fault reaction active (0x4F, 0x0F).
    FaultReactionActive,
    /// Fault (0x4F, 0x08).
    Fault,
}

impl State {
    const PATTERNS: [(State, u16, u16); 8] = [
        (State::NotReadyToSwitchOn, 0x4F, 0x00),
        (State::SwitchOnDisabled, 0x4F, 0x40),
        (State::ReadyToSwitchOn, 0x6F, 0x21),
        (State::SwitchedOn, 0x6F, 0x23),
        (State::OperationEnabled, 0x6F, 0x27),
        (State::QuickStopActive, 0x6F, 0x07),
        (State::FaultReactionActive, 0x4F, 0x0F),
        (State::Fault, 0x4F, 0x08),
    ];

    /// The state a statusword reports; `None` for a pattern that is none.
    pub fn from_statusword(sw: u16) -> Option<State> {
        State::PATTERNS
            .iter()
            .find(|(_, m, v)| sw & m == *v)
            .map(|(s, _, _)| *s)
    }

    /// The statusword bits of this state (the pattern's value).
    pub fn statusword(self) -> u16 {
        State::PATTERNS
            .iter()
            .find(|(s, _, _)| *s == self)
            .map_or(0, |(_, _, v)| *v)
    }
}

/// Controlword commands.
pub mod controlword {
    /// Shutdown: to ready to switch on.
    pub const SHUTDOWN: u16 = 0x06;
    /// Switch on.
    pub const SWITCH_ON: u16 = 0x07;
    /// Enable operation.
    pub const ENABLE_OPERATION: u16 = 0x0F;
    /// Disable operation (same bits as switch on).
    pub const DISABLE_OPERATION: u16 = 0x07;
    /// Disable voltage.
    pub const DISABLE_VOLTAGE: u16 = 0x00;
    /// Quick stop.
    pub const QUICK_STOP: u16 = 0x02;
    /// Fault reset (rising edge of bit 7).
    pub const FAULT_RESET: u16 = 0x80;
}

/// The drive side of the state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Drive {
    state: State,
    last_cw: u16,
}

impl Default for Drive {
    fn default() -> Self {
        Drive::new()
    }
}

impl Drive {
    /// A drive after power-up: it initialises itself into switch on disabled.
    pub fn new() -> Self {
        Drive {
            state: State::SwitchOnDisabled,
            last_cw: 0,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Whether the drive may apply torque.
    pub fn torque_enabled(&self) -> bool {
        self.state == State::OperationEnabled
    }

    /// A fault occurred: fault reaction, then fault.
    pub fn fault(&mut self) {
        self.state = State::FaultReactionActive;
    }

    /// The fault reaction has ended (the drive stopped).
    pub fn fault_reaction_done(&mut self) {
        if self.state == State::FaultReactionActive {
            self.state = State::Fault;
        }
    }

    /// A quick stop has brought the motor to rest: disable.
    pub fn quick_stop_done(&mut self) {
        if self.state == State::QuickStopActive {
            self.state = State::SwitchOnDisabled;
        }
    }

    /// Apply a controlword; returns the new state. Commands are decoded by
    /// the bit patterns of CiA 402 (bits 0-3 and 7).
    pub fn apply(&mut self, cw: u16) -> State {
        use State::*;
        let rising_reset = cw & 0x80 != 0 && self.last_cw & 0x80 == 0;
        self.last_cw = cw;
        let low = cw & 0x0F;
        let disable_voltage = low & 0x02 == 0;
        let quick_stop = low & 0x06 == 0x02;
        let shutdown = low & 0x07 == 0x06;
        let switch_on = low & 0x0F == 0x07;
        let enable = low & 0x0F == 0x0F;
        self.state = match self.state {
            Fault if rising_reset => SwitchOnDisabled,
            Fault | FaultReactionActive | NotReadyToSwitchOn => self.state,
            SwitchOnDisabled if shutdown => ReadyToSwitchOn,
            SwitchOnDisabled => SwitchOnDisabled,
            ReadyToSwitchOn if switch_on => SwitchedOn,
            ReadyToSwitchOn if enable => OperationEnabled,
            ReadyToSwitchOn if disable_voltage || quick_stop => SwitchOnDisabled,
            ReadyToSwitchOn => ReadyToSwitchOn,
            SwitchedOn if enable => OperationEnabled,
            SwitchedOn if shutdown => ReadyToSwitchOn,
            SwitchedOn if disable_voltage || quick_stop => SwitchOnDisabled,
            SwitchedOn => SwitchedOn,
            OperationEnabled if quick_stop => QuickStopActive,
            OperationEnabled if switch_on => SwitchedOn,
            OperationEnabled if shutdown => ReadyToSwitchOn,
            OperationEnabled if disable_voltage => SwitchOnDisabled,
            OperationEnabled => OperationEnabled,
            QuickStopActive if disable_voltage => SwitchOnDisabled,
            QuickStopActive if enable => OperationEnabled,
            QuickStopActive => QuickStopActive,
        };
        self.state
    }
}

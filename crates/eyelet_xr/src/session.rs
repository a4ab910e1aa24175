//! The OpenXR session lifecycle (OpenXR 1.0, §9.3 "Session Lifecycle") as a pure state
//! machine: the runtime reports states, the machine says what the application must do, so
//! the OpenXR headset and the mock share one tested implementation.
//!
//! The spec's diagram: `IDLE → READY` (the app calls `xrBeginSession`) `→ SYNCHRONIZED ⇄
//! VISIBLE ⇄ FOCUSED`, back down to `SYNCHRONIZED → STOPPING` (the app calls
//! `xrEndSession`) `→ IDLE`, then `READY` again or `EXITING` (the app destroys the
//! session); `LOSS_PENDING` can come from any state (the app destroys the session).
//!
//! ```
//! use eyelet_xr::{SessionAction, SessionMachine, SessionState};
//! let mut session = SessionMachine::new();
//! assert_eq!(session.on_state_changed(SessionState::Idle), SessionAction::None);
//! assert_eq!(session.on_state_changed(SessionState::Ready), SessionAction::Begin);
//! assert!(session.is_running());
//! ```

/// A session state, as `XrSessionState` names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SessionState {
    /// Before the first state event.
    Unknown,
    /// Created, not running.
    Idle,
    /// The runtime wants the app to begin the session.
    Ready,
    /// Frames are synchronized with the display but not shown.
    Synchronized,
    /// Frames are shown, without input focus.
    Visible,
    /// Frames are shown and the app has input.
    Focused,
    /// The runtime wants the app to end the session.
    Stopping,
    /// The session is about to be lost (the device went away).
    LossPending,
    /// The runtime wants the app to destroy the session and quit.
    Exiting,
}

/// What the application must do after a state change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SessionAction {
    /// Nothing: keep running frames if running, else keep polling events.
    None,
    /// Call `xrBeginSession`, then run frames.
    Begin,
    /// Stop running frames and call `xrEndSession`.
    End,
    /// Destroy the session and leave.
    Exit,
}

/// The session's state and whether it is running (between `xrBeginSession` and
/// `xrEndSession`), updated from the runtime's state events.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SessionMachine {
    state: SessionState,
    running: bool,
    exit_requested: bool,
    unexpected: Vec<(SessionState, SessionState)>,
}

impl Default for SessionMachine {
    fn default() -> Self {
        Self::new()
    }
}

impl SessionMachine {
    /// A session just created: state unknown, not running.
    #[must_use]
    pub fn new() -> Self {
        Self {
            state: SessionState::Unknown,
            running: false,
            exit_requested: false,
            unexpected: Vec::new(),
        }
    }

    /// The last state the runtime reported.
    #[must_use]
    pub fn state(&self) -> SessionState {
        self.state
    }

    /// Between `Begin` and `End`: the app must wait, begin and end frames.
    #[must_use]
    pub fn is_running(&self) -> bool {
        self.running
    }

    /// Whether the app has input focus (actions are live).
    #[must_use]
    pub fn is_focused(&self) -> bool {
        self.state == SessionState::Focused
    }

    /// Whether [`request_exit`](Self::request_exit) was called.
    #[must_use]
    pub fn exit_requested(&self) -> bool {
        self.exit_requested
    }

    /// Transitions the runtime reported that the spec's diagram does not have, as
    /// `(from, to)`. They are followed anyway (the runtime is the authority) and logged.
    #[must_use]
    pub fn unexpected(&self) -> &[(SessionState, SessionState)] {
        &self.unexpected
    }

    /// The app wants to quit (it calls `xrRequestExitSession` while running): the runtime
    /// answers with `STOPPING` (end the session), then `IDLE`, then `EXITING` (leave). Not
    /// running, the app may leave at once: the answer is then [`SessionAction::Exit`].
    pub fn request_exit(&mut self) -> SessionAction {
        self.exit_requested = true;
        if self.running {
            SessionAction::None
        } else {
            SessionAction::Exit
        }
    }

    /// Takes the runtime's new state and says what to do.
    pub fn on_state_changed(&mut self, state: SessionState) -> SessionAction {
        use SessionState as S;
        if !Self::is_transition(self.state, state) {
            tracing::warn!(
                "OpenXR session went from {:?} to {state:?}, which the spec's lifecycle does not have",
                self.state
            );
            self.unexpected.push((self.state, state));
        }
        self.state = state;
        match state {
            S::Ready if !self.running && !self.exit_requested => {
                self.running = true;
                SessionAction::Begin
            }
            // An exit was asked for before the runtime got ready: do not begin.
            S::Ready if !self.running => SessionAction::Exit,
            S::Stopping if self.running => {
                self.running = false;
                SessionAction::End
            }
            S::Exiting | S::LossPending => {
                self.running = false;
                SessionAction::Exit
            }
            _ => SessionAction::None,
        }
    }

    /// Whether `from → to` is an edge of the spec's lifecycle diagram.
    #[must_use]
    pub fn is_transition(from: SessionState, to: SessionState) -> bool {
        use SessionState as S;
        matches!(
            (from, to),
            (S::Unknown, S::Idle)
                | (S::Idle, S::Ready | S::Exiting)
                | (S::Ready, S::Synchronized)
                | (S::Synchronized, S::Visible | S::Stopping)
                | (S::Visible, S::Focused | S::Synchronized)
                | (S::Focused, S::Visible)
                | (S::Stopping, S::Idle)
                | (_, S::LossPending)
        )
    }
}

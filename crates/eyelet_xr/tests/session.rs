//! The session state machine against the OpenXR 1.0 lifecycle diagram (§9.3): every edge,
//! what the app must do at each, and an exit asked for by the app.

use eyelet_xr::{SessionAction, SessionMachine, SessionState as S};

/// Feeds `states` and returns the actions, checking none was off the diagram.
fn drive(machine: &mut SessionMachine, states: &[S]) -> Vec<SessionAction> {
    let actions = states
        .iter()
        .map(|&s| machine.on_state_changed(s))
        .collect();
    assert!(
        machine.unexpected().is_empty(),
        "expected only the diagram's edges, got {:?}",
        machine.unexpected()
    );
    actions
}

#[test]
fn a_full_lifecycle_begins_at_ready_ends_at_stopping_and_exits_at_exiting() {
    let mut m = SessionMachine::new();
    use SessionAction::{Begin, End, Exit, None};
    let states = [
        S::Idle,
        S::Ready,
        S::Synchronized,
        S::Visible,
        S::Focused,
        S::Visible,
        S::Synchronized,
        S::Stopping,
        S::Idle,
        S::Exiting,
    ];
    let actions = drive(&mut m, &states);
    assert_eq!(
        actions,
        [None, Begin, None, None, None, None, None, End, None, Exit]
    );
    assert!(!m.is_running());
}

#[test]
fn every_edge_of_the_diagram_is_a_transition_and_skipping_a_state_is_not() {
    let edges = [
        (S::Unknown, S::Idle),
        (S::Idle, S::Ready),
        (S::Idle, S::Exiting),
        (S::Ready, S::Synchronized),
        (S::Synchronized, S::Visible),
        (S::Synchronized, S::Stopping),
        (S::Visible, S::Focused),
        (S::Visible, S::Synchronized),
        (S::Focused, S::Visible),
        (S::Stopping, S::Idle),
    ];
    for (from, to) in edges {
        assert!(
            SessionMachine::is_transition(from, to),
            "{from:?} -> {to:?}"
        );
    }
    let all = [
        S::Unknown,
        S::Idle,
        S::Ready,
        S::Synchronized,
        S::Visible,
        S::Focused,
        S::Stopping,
        S::LossPending,
        S::Exiting,
    ];
    for from in all {
        assert!(
            SessionMachine::is_transition(from, S::LossPending),
            "{from:?}"
        );
        for to in all {
            let expected = edges.contains(&(from, to)) || to == S::LossPending;
            assert_eq!(
                SessionMachine::is_transition(from, to),
                expected,
                "{from:?} -> {to:?}"
            );
        }
    }
}

#[test]
fn a_session_that_restarts_begins_again_at_the_second_ready() {
    let mut m = SessionMachine::new();
    let states = [
        S::Idle,
        S::Ready,
        S::Synchronized,
        S::Stopping,
        S::Idle,
        S::Ready,
    ];
    let actions = drive(&mut m, &states);
    assert_eq!(actions.last(), Some(&SessionAction::Begin));
    assert!(m.is_running());
}

#[test]
fn loss_pending_exits_from_any_state_and_stops_running() {
    for before in [
        &[S::Idle][..],
        &[S::Idle, S::Ready],
        &[S::Idle, S::Ready, S::Synchronized, S::Visible, S::Focused],
    ] {
        let mut m = SessionMachine::new();
        drive(&mut m, before);
        assert_eq!(m.on_state_changed(S::LossPending), SessionAction::Exit);
        assert!(!m.is_running(), "after {before:?}");
    }
}

#[test]
fn an_exit_request_while_running_ends_at_stopping_and_exits_at_exiting() {
    let mut m = SessionMachine::new();
    drive(
        &mut m,
        &[S::Idle, S::Ready, S::Synchronized, S::Visible, S::Focused],
    );
    assert!(m.is_focused());
    assert_eq!(m.request_exit(), SessionAction::None, "the runtime answers");
    let actions = drive(
        &mut m,
        &[
            S::Visible,
            S::Synchronized,
            S::Stopping,
            S::Idle,
            S::Exiting,
        ],
    );
    assert_eq!(
        actions,
        [
            SessionAction::None,
            SessionAction::None,
            SessionAction::End,
            SessionAction::None,
            SessionAction::Exit
        ]
    );
}

#[test]
fn an_exit_request_before_the_session_runs_leaves_at_once_and_never_begins() {
    let mut m = SessionMachine::new();
    drive(&mut m, &[S::Idle]);
    assert_eq!(m.request_exit(), SessionAction::Exit);
    assert_eq!(m.on_state_changed(S::Ready), SessionAction::Exit);
    assert!(!m.is_running());
}

#[test]
fn an_off_diagram_transition_is_followed_and_reported() {
    let mut m = SessionMachine::new();
    m.on_state_changed(S::Idle);
    // A runtime that jumps from IDLE to FOCUSED: followed, remembered.
    assert_eq!(m.on_state_changed(S::Focused), SessionAction::None);
    assert_eq!(m.state(), S::Focused);
    assert_eq!(m.unexpected(), &[(S::Idle, S::Focused)]);
}

#!/usr/bin/env bash
# The main job: validate the three IIVC missions, fly Tasks 1-3 closed loop in the
# simulator (IIVC-like sea, the paper's 2.5 x 1.4 m catamaran, seeded ball layouts,
# track-level perception noise), score them as the competition would, write the report
# of Task 3, replay its log, run a small Task 3 campaign and the scripted scenarios.
# Needs no hardware, broker or network.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mk=.venv/bin/missionkit
echo "== validate"
$mk validate missions/task1_path.yaml missions/task2_obstacle.yaml missions/task3_rescue.yaml
echo
echo "== task3_rescue state machine"
$mk graph missions/task3_rescue.yaml
for task in task1_path:task1_iivc task2_obstacle:task2_iivc task3_rescue:task3_iivc; do
    mission=${task%%:*}
    world=${task##*:}
    echo
    echo "== simulated $mission (world $world, seed 0)"
    $mk sim "missions/$mission.yaml" --world "worlds/$world.yaml" \
        --vessel vessels/iivc_catamaran.yaml --seed 0 --out "runs/main-$mission" -q
    $mk score "runs/main-$mission"
done
echo
echo "== report of the Task 3 run (PNGs and one HTML page)"
$mk report runs/main-task3_rescue
echo
echo "== replay of the Task 3 log: the same decisions at every tick"
$mk replay runs/main-task3_rescue
echo
echo "== Task 3 campaign: 6 seeded layouts on every core"
$mk campaign missions/task3_rescue.yaml --world worlds/task3_iivc.yaml --trials 6 \
    --out runs/main-campaign-task3 -q \
    || echo "(not every trial passed: runs/main-campaign-task3/report.html says why)"
echo
echo "== scripted scenarios (Tasks 1-3, kinematic boat)"
$mk test scenarios/

# Test the competition's navigation alone: `localize` becomes a test node that
# succeeds after 2 s of simulated time and sets the odometer to the true pose,
# as a perfect localizer would (docs/missions.md, "Substitution rules").
#
#   istallion sim missions/competition.yaml --substitute missions/substitutions/localize_stub.yaml
description: "localize replaced by a test node: 2 s, then the true pose"
substitutions:
  - name: localize
    with:
      test: {result: SUCCESS, after_s: 2, pose: truth, corner: "${start_corner}", message: "localize stubbed out"}

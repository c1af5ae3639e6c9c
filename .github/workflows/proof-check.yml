# Proof check: every connected swarm of up to 7 robots, every SSYNC schedule.
# The job fails on any exit status other than 0 (1 = a property is violated,
# 2 = bad input, 3 = incomplete search), and the reports are kept either way.
name: proof-check

on:
  push:
  pull_request:
  workflow_dispatch:

jobs:
  proof-check:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install the verifier
        run: pip install -e .
      - name: Check the paper's algorithm for every swarm of up to 7 robots
        run: verify --max-robots 7 --report-dir reports
      - name: Upload the reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: proof-check-reports
          path: reports/

import os
import sys

HERE = os.path.dirname(__file__)
sys.path.insert(0, HERE)  # tests import their helpers (fakes.py) by name

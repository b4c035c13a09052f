import sys
from pathlib import Path

# Hand-written fixtures live in tests/handwritten; make them importable as `handwritten`.
sys.path.insert(0, str(Path(__file__).parent))

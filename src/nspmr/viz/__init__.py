"""Pictures: static plots (:mod:`.plots`) and animations (:mod:`.animate`) of runs."""

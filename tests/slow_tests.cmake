# filled after timing

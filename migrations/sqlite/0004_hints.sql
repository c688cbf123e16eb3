-- Position hints of a submission (issue 21): where the caller says the photo was
-- taken, WGS 84 degrees and a radius in metres. All three set or all NULL.
ALTER TABLE jobs ADD COLUMN hint_latitude  REAL;
ALTER TABLE jobs ADD COLUMN hint_longitude REAL;
ALTER TABLE jobs ADD COLUMN hint_radius_m  REAL;

# The long tests (ctest label "long"): sweeps, campaigns and cold starts that take over 5 s
# each. `./scripts/test.sh` (the README's test command) skips them; `./scripts/test.sh --all`
# and CI run them. Included by ctest after the discovered GoogleTest cases (TEST_INCLUDE_FILES),
# so the names below exist when it runs.
foreach(name
    ContinuationTest.StrokeWithRotationAgreesWithIndependentColdStarts
    ContinuationTest.FollowsAnElasticaBranchThroughAFold
    SweepTest.SymmetricFamilyCoversTheGridAndComesOutSymmetric
    BoxSearchTest.RotationWithTheBoxFromAColdStart
    BoxSweepTest.RotationSweepWithTheBoxCoversTheGridWithStructureEvents
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/DisplacedRotation
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/FixedLegAngle
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/FixedLegAngles
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/CornerStroke
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/OpenLegs
    GlobalSearchSymmetryTest.RotatedAndMirroredTargetsGiveTheSameEnergy
    SecondOrderTest.FixedEndpointVerdictChangesAtTheConjugateTime
    SecondOrderTest.ReferenceExtremalsAreMinimaAndTheDirectMethodAgrees
    SecondOrderTest.SaddleExtremalsOfTwoFamiliesAreNotMinima
    SecondOrderTest.SymmetryDirectionsAreQuotientedOnStrokeTargets
    AtlasTest.RotationReducedMapEqualsTheUnreducedGridAndColdStarts
    AtlasTest.FixedHeadingMapIsMirrorSymmetricAndNotAboveColdStarts
    AtlasTest.ResumedRunEqualsAnUninterruptedOne)
  set_tests_properties(${name} PROPERTIES LABELS long)
endforeach()
